# Staubli TX200 with identified flexibility (paper section 4.3): 6 actuated
# joints, tri-axial joint flexibility at every joint (18 DOF) and two-axis
# lumped bending at 4 points along the upper arm and 4 along the forearm
# (16 DOF): 40 DOF.  SI units (m, kg, rad, N.m/rad, N.m.s/rad).
#
# Geometry: modified Denavit-Hartenberg (Craig), [alpha_{i-1}, a_{i-1}, d_i,
# theta offset]; the base height 0.642 m is d_1.  Link shapes (inertia about
# the CoM, body axes) are solid cylinders: axial m r^2/2, transverse
# m (3 r^2 + L^2)/12, written out below.  Damping is 1e-3 x stiffness.
# Every value and assumption is documented in docs/models.md.
name: tx200
description: Staubli TX200, 6 actuated + 34 flexible DOF (40 DOF)
gravity: [0, 0, -9.81]
bodies:
  - name: link1                  # turret: cylinder r 0.3, h 0.6 about z1
    parent: base
    joint: {type: revolute, origin: {mdh: [0, 0, 0.642, 0]}, armature: 40}
    flex: {triaxial: {kz: 3.0e6, kx: 9.0e6, ky: 9.0e6,
                      dz: 3.0e3, dx: 9.0e3, dy: 9.0e3}}
    mass: 250
    com: [0.1, 0, -0.1]
    inertia: {xx: 250*(3*0.3*0.3 + 0.6*0.6)/12, yy: 250*(3*0.3*0.3 + 0.6*0.6)/12,
              zz: 250*0.3*0.3/2}
  - name: link2                  # upper arm: cylinder r 0.15, L 0.95 along x2
    parent: link1
    joint: {type: revolute, origin: {mdh: [-pi/2, 0.25, 0, -pi/2]},
            armature: 40}
    flex: {triaxial: {kz: 4.0e6, kx: 1.2e7, ky: 1.2e7,
                      dz: 4.0e3, dx: 1.2e4, dy: 1.2e4}}
    mass: 220
    com: [0.475, 0, 0]
    inertia: {xx: 220*0.15*0.15/2, yy: 220*(3*0.15*0.15 + 0.95*0.95)/12,
              zz: 220*(3*0.15*0.15 + 0.95*0.95)/12}
    segments: {n: 5, axis: x, length: 0.95, k: 1.0e7, d: 1.0e4}
  - name: link3                  # elbow + forearm: cylinder r 0.12, L 0.8 along y3
    parent: link2
    joint: {type: revolute, origin: {mdh: [0, 0.95, 0, -pi/2]}, armature: 20}
    flex: {triaxial: {kz: 2.0e6, kx: 6.0e6, ky: 6.0e6,
                      dz: 2.0e3, dx: 6.0e3, dy: 6.0e3}}
    mass: 120
    com: [0, 0.4, 0]
    inertia: {xx: 120*(3*0.12*0.12 + 0.8*0.8)/12, yy: 120*0.12*0.12/2,
              zz: 120*(3*0.12*0.12 + 0.8*0.8)/12}
    segments: {n: 5, axis: y, length: 0.8, k: 1.0e7, d: 1.0e4}
  - name: link4                  # forearm roll: cylinder r 0.12, h 0.3 behind the wrist
    parent: link3
    joint: {type: revolute, origin: {mdh: [-pi/2, 0, 0.8, 0]}, armature: 4}
    # the forearm tilts in the elbow bearing, not at the wrist: the tilting
    # springs pivot at -d_4 along z4 (docs/models.md)
    flex: {triaxial: {kz: 4.0e5, kx: 1.2e6, ky: 1.2e6,
                      dz: 4.0e2, dx: 1.2e3, dy: 1.2e3, pivot: -0.8}}
    mass: 80
    com: [0, 0, -0.15]
    inertia: {xx: 80*(3*0.12*0.12 + 0.3*0.3)/12, yy: 80*(3*0.12*0.12 + 0.3*0.3)/12,
              zz: 80*0.12*0.12/2}
  - name: link5                  # wrist: cylinder r 0.08, h 0.2 about z5
    parent: link4
    joint: {type: revolute, origin: {mdh: [pi/2, 0, 0, 0]}, armature: 4}
    flex: {triaxial: {kz: 3.0e5, kx: 9.0e5, ky: 9.0e5,
                      dz: 3.0e2, dx: 9.0e2, dy: 9.0e2}}
    mass: 25
    inertia: {xx: 25*(3*0.08*0.08 + 0.2*0.2)/12, yy: 25*(3*0.08*0.08 + 0.2*0.2)/12,
              zz: 25*0.08*0.08/2}
  - name: link6                  # flange: disc r 0.06, h 0.05 behind the flange face
    parent: link5
    joint: {type: revolute, origin: {mdh: [-pi/2, 0, 0.194, pi]}, armature: 2}
    flex: {triaxial: {kz: 1.5e5, kx: 4.5e5, ky: 4.5e5,
                      dz: 1.5e2, dx: 4.5e2, dy: 4.5e2}}
    mass: 5
    com: [0, 0, -0.025]
    inertia: {xx: 5*(3*0.06*0.06 + 0.05*0.05)/12, yy: 5*(3*0.06*0.06 + 0.05*0.05)/12,
              zz: 5*0.06*0.06/2}
  - name: spindle                # cylinder r 0.06, h 0.25 from flange to tool tip
    parent: link6
    joint: {type: fixed}
    mass: {param: spindle_mass, value: 30}
    com: [0, 0, 0.125]
    inertia: {xx: 30*(3*0.06*0.06 + 0.25*0.25)/12, yy: 30*(3*0.06*0.06 + 0.25*0.25)/12,
              zz: 30*0.06*0.06/2}
tcp: {body: link6, xyz: [0, 0, 0.25]}   # 250 mm beyond the flange, along z6
poses:
  # TCP at (1.14, 0, 0.52) m, tool axis (TCP z) pointing down (-z)
  milling: [0, 0.35271259111850489, 2.0102786649832849, 0, 0.77860139748800339, 0]
  # upper arm vertical, forearm horizontal, tool down: TCP at (1.05, 0, 1.148)
  home: [0, 0, pi/2, 0, pi/2, 0]
