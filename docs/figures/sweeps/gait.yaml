# The optimised gait of docs/sweeps.md: the fastest propulsion law of the
# paper body with the peak torque |M3| held to that of the paper's law
# (3.2771 N m for lambda = 1 m, alpha = [1, -0.75, 1] 1/m).
base: ../../../examples/propulsion.yaml
set:
  output.snapshots: [0]
vary:
  gait.wavelength: {min: 0.5, max: 3}
  gait.alpha[0]: {min: 0, max: 2}
  gait.alpha[2]: {min: 0.2, max: 2}
objective: {maximize: metrics.forward_speed}
constraints: ["metrics.torque.M3.peak <= 3.2771330134531169"]
evaluations: 120
algorithm: cobyla
