# straight.yaml with the same pass as a G-code program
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
  start: [0, -6, 10]
  gcode: straight.nc
simulation:
  step: 2
