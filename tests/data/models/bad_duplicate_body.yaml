name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1]}
    mass: 1
    inertia: {xx: 1, yy: 1, zz: 1}
  - name: a
    parent: base
    joint: {type: revolute, axis: [1, 0, 0]}
tcp: {body: a}
