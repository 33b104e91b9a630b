name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, origin: {mdh: [0, 0, 1, 0], xyz: [0, 0, 1]}}
    mass: 1
    inertia: {xx: 1, yy: 1, zz: 1}
tcp: {body: a}
