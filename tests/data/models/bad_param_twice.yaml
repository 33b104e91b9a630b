parameters: {payload: 3}
name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1]}
    mass: {param: payload, value: 3}
    inertia: {xx: 1, yy: 1, zz: 1}
tcp: {body: a}
