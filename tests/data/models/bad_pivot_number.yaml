name: m
bodies:
  - name: a
    parent: base
    joint: {type: revolute, axis: [0, 0, 1]}
    flex: {triaxial: {kz: 1, kx: 1, ky: 1, dz: 1, dx: 1, dy: 1,
                      pivot: 1e999}}
    mass: 1
    inertia: {xx: 1, yy: 1, zz: 1}
tcp: {body: a}
