# The planar 2R arm (reach 1.8 m) sent along y at x = 1.795 m: the target
# leaves the workspace at y = 134 mm, about 0.16 s into the pass.  The
# simulation must stop there with the time in its message, and leave the
# output directory as it was.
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
  max: [30, 300, 0]
  spacing: 0.5
  placement: {position: [1795, 0, 2], rpy: [0, 0, 0]}
path:
  start: [0, 0, -2]
  moves:
    - to: [0, 250, -2]
      feed: 60000
simulation:
  step: 2
robot:
  model: ../../../models/planar2r_flex.yaml
  pose: milling
  task: [x, y]
controller:
  drive: computed-torque
  kp: 2500
  kd: 100
integrator:
  accel: 20000
