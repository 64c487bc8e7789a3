# anguilla resolved configuration
body:
  profile: paper2006
  length: 2
  density: 1000
  semi_axes: [0.05, 0.075]
  discretization: continuous
  vertebrae: 12
  joint: spherical
  control: gait
  pd_gains: [100, 1]
  feedforward: true
  passive: []
  stiffness: 0
  damping: 0
fluid:
  model: morison
  density: 1000
  C1: 0.01
  C2: 1
  C3: 1
  C4: 1
  C5: 1
  C6: 1
  C7: 1
  head_drag: 1.7671458676442586
  head_added_mass: 0.44178646691106455
  current: [0, 0, 0]
gait:
  type: propulsion
  alpha: [1, -0.75, 1.9679493225137163]
  wavelength: 0.874290663342969
  period: 1
  t_start: 0
  t_ramp: 1
  k1_offset: 0
  k1_amplitude: 0
  k2_offset: 0
  k3_offset: 0
  times: [2, 4, 6, 9, 11, 13]
  file: ""
  periodic: false
  wave:
    K1: {envelope: [], wavelength: 1, period: 1, phase: 0, offset: 0, t_start: 0, t_ramp: 1, schedule: [2, 4, 6, 9, 11, 13], schedule_value: 0}
    K2: {envelope: [], wavelength: 1, period: 1, phase: 0, offset: 0, t_start: 0, t_ramp: 1, schedule: [2, 4, 6, 9, 11, 13], schedule_value: 0}
    K3: {envelope: [], wavelength: 1, period: 1, phase: 0, offset: 0, t_start: 0, t_ramp: 1, schedule: [2, 4, 6, 9, 11, 13], schedule_value: 0}
initial:
  position: [0, 0, 0]
  orientation: [1, 0, 0, 0]
  velocity: [0, 0, 0]
  angular_velocity: [0, 0, 0]
numerics:
  nodes: 81
  dt: 0.02
  t_end: 10
  integrator: rk4
  rtol: 1e-08
  atol: 1e-10
  closure_bound: 0
output:
  every: 0.02
  snapshots: [0]
  probes: [1]
