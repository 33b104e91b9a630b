name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1]}
    mass: 1
    inertia: {xx: 1, yy: 1, zz: 1}
    segments: {n: 4, axis: x, length: 10, k: 1e6, d: 10}
tcp: {body: a}
