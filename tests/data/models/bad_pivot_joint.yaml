name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1], pivot: -0.5}
    mass: 1
    inertia: {xx: 1, yy: 1, zz: 1}
tcp: {body: a}
