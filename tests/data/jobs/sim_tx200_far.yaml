# jobs/tx200-face.yaml with the block 3 m from the robot: the first target
# is out of reach, so the simulation fails before its first step.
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
  min: [0, 0, -10]
  max: [30, 100, 0]
  spacing: 0.1
  placement: {position: [3000, -50, 522], rpy: [0, 0, 0]}
path:
  start: [0, -8, -2]
  moves:
    - to: [0, 108, -2]
robot:
  model: ../../../models/tx200.yaml
  pose: milling
controller:
  drive: computed-torque
  kp: 2500
  kd: 100
