# a small tree in scrambled file order: the reader must order it
# depth-first from the base, children in file order: d, a, b, c2, f, c1, e
name: tree
bodies:
  - name: c2
    parent: b
    joint: {type: revolute, axis: [1, 0, 0], origin: {xyz: [0, 0, 0.3]}}
    mass: 1
  - name: b
    parent: a
    joint: {type: prismatic, axis: [0, 0, 2]}     # normalised to [0, 0, 1]
    mass: 1
  - name: d
    parent: base
    joint: {type: revolute, axis: [0, 0, 1]}
    mass: 2
  - name: f
    parent: c2
    joint: {type: fixed, origin: {xyz: [0.1, 0, 0]}}
    mass: {param: payload}
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1], armature: 0.5}
    mass: 3
    inertia: {xx: 0.1, yy: 0.2, zz: 0.25, xy: 0.01}
  - name: c1
    parent: b
    joint: {type: revolute, axis: [0, 1, 0], actuated: false, k: 100, d: 2}
    mass: 1
  - name: e
    parent: a
    joint: {type: revolute, axis: [0, 1, 0]}
parameters: {payload: 4, unused: 7}
tcp: {body: f, xyz: [0, 0, 0.05]}
poses:
  zero: [0, 0, 0, 0, 0]
  bent: [0.1, -0.2, 0.3, 0.4, 0.5]
