# The paper's operation (section 4) cut by the planar 2R arm with gearbox flexibility (paper section 4.2):
# face milling of the Al6060 stand-in, D10 mm, 2 teeth, 30 deg helix,
# half immersion (a_e = 5 mm), a_p = 2 mm, 11250 rpm, 0.13 mm/tooth, one
# down-milling pass along y (M3) that starts and ends outside the material.
# The machined wall is the block's x = 5 mm face (its normal is +x in the
# stock frame); see jobs/face-milling.yaml for the milling sections.
# Units: mm, deg, mm/min, mm/s^2 (docs/job-format.md).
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
  min: [0, 0, -10]
  max: [30, 100, 0]
  spacing: 0.1
  # the middle of the pass, (0, 50, -2) in the stock frame, at the TCP of
  # the model's pose 'milling'
  placement: {position: [1200, -50, 2], rpy: [0, 0, 0]}
path:
  # 15 mm of approach before the tool touches the block (y = -5): the
  # start's feed ramp has died out in the servo and the structure by the
  # entry, so the entry transient is the cut's alone (docs/results.md)
  start: [0, -20, -2]
  moves:
    - to: [0, 108, -2]
simulation:
  step: 1            # deg of spindle rotation per time step
  slice: 0.1
  bins: 180
  removal_every: 360
robot:
  model: ../models/planar2r_flex.yaml
  pose: milling        # the IK's start and the tool orientation of the pass
  task: [x, y]           # a planar arm controls the TCP's x and y
controller:
  # computed torque on the rigid model: e'' + kd e' + kp e = 0 for the
  # model the controller believes in (critically damped at 50 rad/s)
  drive: computed-torque
  kp: 2500     # 1/s^2
  kd: 100      # 1/s
  period: 0    # ms; 0: continuous (no zero-order hold)
integrator:
  accel: 2000        # mm/s^2: the feed ramps up and down at each corner
  # 1e-5 m/s (rad/s) instead of the library's 1e-6: a velocity error of
  # atol_v over a 1 deg step (15 us) moves a position by 1.5e-10, below
  # atol_q; measured against rtol 1e-8 runs, the deviation agrees to
  # 0.1 um as at 1e-6, with 20% fewer IDA steps on the TX200
  # (docs/simulation.md, "Tolerances")
  atol_v: 1e-5
