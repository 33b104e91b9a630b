# tests/cli/compensate.sh: the job states its compensation settings
# A short jobs/toolmass-face.yaml for the compensation tests
# (tests/test_comp.c, tests/cli/compensate.sh): the same tool, material
# and cut (down milling, a_e = 5 mm, a_p = 2 mm, 11250 rpm, 0.13 mm/tooth)
# by the 200 kg tool mass on x/y springs, through a 20 mm block on a 36 mm
# pass that starts and ends 8 mm outside it (entry, steady cut, exit), at
# 4 deg of spindle rotation per step (0.76 s simulated, 12874 steps).
# The integrator runs tighter than its defaults (rtol 1e-5, atol_q 1e-9
# m): at those, eq. 8's cost moves by about 5e-3 of itself, at random,
# when a node moves by 0.2 um, which drowns stage 4's finite differences
# (1 um steps); at these it is smooth to about 1e-6 of itself there
# (docs/compensation.md, "Finite differences and the integrator").
tool:
  diameter: 10
  teeth: 2
  helix: 30
  flute_length: 20
material: ../../../models/materials/al6060.yaml
spindle:
  rpm: 11250
  direction: M3
feed_per_tooth: 0.13
stock:
  min: [0, 0, -5]
  max: [15, 20, 0]
  spacing: 0.1
  # the middle of the pass, (0, 10, -2) in the stock frame, at the TCP of
  # the model's pose 'milling'
  placement: {position: [0, -10, 2], rpy: [0, 0, 0]}
path:
  start: [0, -8, -2]
  moves:
    - to: [0, 28, -2]
simulation:
  step: 4
robot:
  model: ../../../models/toolmass.yaml
  pose: milling
  task: [x, y]
controller:
  drive: prescribed
integrator:
  accel: 2000
  rtol: 1e-7
  atol_q: 1e-13     # m
  atol_v: 1e-11     # m/s
compensation:
  stages: [mirror]
  method: lbfgs
  threshold: 25
  min_spacing: 3
  opt_vel: false
