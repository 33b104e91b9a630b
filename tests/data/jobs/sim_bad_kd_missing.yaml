# Bad input for tests/cli/simulate.sh: computed torque without its kd
# gain.  Must exit 2 at this file's controller mapping (line 27, col 3).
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
  placement: {position: [1200, -15, 2], rpy: [0, 0, 0]}
path:
  start: [0, -5, -2]
  moves:
    - to: [0, 5, -2]
robot:
  model: ../../../models/planar2r_flex.yaml
  pose: milling
  task: [x, y]
controller:
  drive: computed-torque
  kp: 2500
