# A short jobs/toolmass-face.yaml for tests/cli/simulate.sh: the same tool,
# material and cut (down milling, a_e = 5 mm, a_p = 2 mm) by the tool mass
# on springs, over a 10 mm pass at 2 deg steps (about 0.23 s simulated).
# The tool starts 3 mm into the block, 2 mm before the wall (stock x = 5)
# begins.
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
  max: [15, 30, 0]
  spacing: 0.1
  placement: {position: [0, -15, 2], rpy: [0, 0, 0]}
path:
  start: [0, -2, -2]
  moves:
    - to: [0, 8, -2]
simulation:
  step: 2
robot:
  model: ../../../models/toolmass.yaml
  pose: milling
  task: [x, y]
controller:
  drive: prescribed
integrator:
  accel: 2000
