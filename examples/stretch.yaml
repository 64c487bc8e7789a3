# The 3-D spiral of section IX.D as a wave gait, with a travelling stretch wave
# and a shear, under the seed's most general platform (body.kinematics:
# reissner, section II): K as in examples/spiral.yaml (K2 = K2off h_o,
# K3 = h_o (alpha h1 + K3off)), and Gamma = E1 + (G1, G2, 0) with
#   G1 = h_o (0.05 sin(2 pi (X - t) + pi/2))  stretch, 5 % travelling with the wave
#   G2 = h_o (0.02 sin(2 pi (X - t)) + 0.01)  shear along t2 (small axis)
# n1 and n2 are then actuated forces (summary.json: metrics.force); n3 is a reaction.
body:
  profile: paper2006
  length: 2.0
  density: 1000.0
  kinematics: reissner   # spherical | universal | extensible | reissner
fluid:
  model: morison
  density: 1000.0
  C1: 0.01
  C2: 1.0
  C3: 1.0
  C4: 1.0
  C5: 1.0
  C6: 1.0
  C7: 1.0
gait:
  type: wave
  wave:
    K2: {offset: 0.5, t_start: 0.0, t_ramp: 1.0}
    K3: {envelope: [1.0, -0.75, 1.0], wavelength: 1.0, period: 1.0, offset: 0.5, t_start: 0.0, t_ramp: 1.0}
    G1: {envelope: [0.05], wavelength: 1.0, period: 1.0, phase: 1.5707963267948966, t_start: 0.0, t_ramp: 1.0}
    G2: {envelope: [0.02], wavelength: 1.0, period: 1.0, offset: 0.01, t_start: 0.0, t_ramp: 1.0}
initial:
  position: [0, 0, 0]
  orientation: [1, 0, 0, 0]
  velocity: [0, 0, 0]
  angular_velocity: [0, 0, 0]
numerics:
  nodes: 81
  dt: 0.02
  t_end: 10.0
  integrator: rk4
output:
  every: 0.02
  snapshots: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  probes: [1.0]
