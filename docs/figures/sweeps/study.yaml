# The design study of docs/sweeps.md: the paper body and propulsion law
# (examples/propulsion.yaml) over wavelength x amplitude (the constant term
# alpha_3 of alpha(X) = a1 X^2 + a2 X + a3), 12 x 10 runs of 10 s.
base: ../../../examples/propulsion.yaml
set:
  output.snapshots: [0]
vary:
  gait.wavelength: {min: 0.5, max: 3, points: 12}
  gait.alpha[2]: {min: 0.2, max: 2, points: 10}
