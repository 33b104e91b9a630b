# The paper's operation (section 4): face milling of an Al6060 block with a
# flat-end mill D10 mm, 2 teeth, 30 deg helix, in half immersion
# (a_e = 5 mm) over a cutting depth a_p = 2 mm, at 11250 rpm and
# 0.13 mm/tooth, in a single straight pass along y that starts and ends
# outside the material.
#
# DOWN milling (climb): the spindle turns clockwise seen from the spindle
# (M3), the tool moves along +y with its centre on the block's x = 0 face
# and the material on the +x side.  Each tooth enters at the x = 0 face
# with the full chip f_z and leaves with a vanishing chip at the machined
# wall x = 5 mm (the stock's -x facing surface, face "-x" in summary.json);
# the floor z = -2 mm is face "+z".
#
# Units: mm, deg, mm/min (docs/job-format.md).
tool:
  diameter: 10
  teeth: 2
  helix: 30
  flute_length: 20
material: ../models/materials/al6060.yaml
spindle:
  rpm: 11250
  direction: M3
feed_per_tooth: 0.13
stock:
  # the block in its own frame, 100 mm along y; the pass takes a 5 mm wide,
  # 2 mm deep strip off its x = 0 edge (a_e a_p L = 1000 mm^3)
  min: [0, 0, -10]
  max: [30, 100, 0]
  spacing: 0.1
path:
  # tip centre, 2 mm below the top face; the same pass as G-code:
  #   path: {start: [0, -8, 10], gcode: face-milling.nc}
  start: [0, -8, -2]
  moves:
    - to: [0, 108, -2]
simulation:
  step: 1            # deg of spindle rotation per time step
  slice: 0.1         # mm, axial slice height
  bins: 180          # chip-memory angles per revolution
  removal_every: 360 # steps between stock updates
