# A short version of jobs/face-milling.yaml for the tests: the same tool,
# material and cut (down milling, a_e = 5 mm, a_p = 2 mm) over a 30 mm
# block, with 2 deg steps.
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
path:
  start: [0, -6, -2]
  moves:
    - to: [0, 36, -2]
simulation:
  step: 2
