# Two-link planar arm with gearbox flexibility (paper section 4.2).
# The arm moves in the horizontal x-y plane; both joint axes are vertical
# (+z), so gravity (-z) does no work on the arm.  Each actuated joint is
# followed by one torsional spring/damper about the same axis.
# DOF order (depth-first): s1, s1_t, s2, s2_t (the paper's q1, q3, q2, q4).
# Links are solid cylinders of radius 0.05 m along their x axis; the tool
# mass s3 is a point mass at the tip of s2.  See docs/models.md.
name: planar2r_flex
description: planar 2R arm, torsional joint flexibility, 30 kg tool mass
gravity: [0, 0, -9.81]
bodies:
  - name: s1
    parent: base
    joint: {type: revolute, axis: [0, 0, 1], armature: 5}
    flex: {torsional: {k: 1.0e6, d: 1000}}
    mass: 100
    com: [0.5, 0, 0]
    # cylinder m=100, L=1.0, r=0.05: xx = m r^2/2, yy = zz = m (3 r^2 + L^2)/12
    inertia: {xx: 0.125, yy: 8.3958333333333339, zz: 8.3958333333333339}
  - name: s2
    parent: s1
    joint: {type: revolute, axis: [0, 0, 1], origin: {xyz: [1.0, 0, 0]},
            armature: 2}
    flex: {torsional: {k: 5.0e5, d: 500}}
    mass: 60
    com: [0.4, 0, 0]
    # cylinder m=60, L=0.8, r=0.05
    inertia: {xx: 0.075, yy: 3.2375, zz: 3.2375}
  - name: s3
    parent: s2
    joint: {type: fixed, origin: {xyz: [0.8, 0, 0]}}
    mass: 30
tcp: {body: s3, xyz: [0, 0, 0], rpy: [pi, 0, 0]}   # tool axis (TCP z) down
poses:
  # TCP at (1.2, 0, 0), elbow left: the middle of a pass along y at x = 1.2
  milling: [-0.72273424781341578, 1.6961241579629622]
  # TCP at (1.2, -0.1, 0): start of a 0.2 m pass along +y
  pass_start: [-0.80351140270355148, 1.6898272062733215]
  home: [0, 1.5707963267948966]
