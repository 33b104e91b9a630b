# flexibility for tree.urdf
shoulder: {triaxial: {kz: 1e5, kx: 2e5, ky: 3e5, dz: 10, dx: 20, dy: 30},
           armature: 0.5}
elbow: {torsional: {k: 4e4, d: 4}, armature: 0.05}   # a motor ahead of a spring needs rotor inertia
rail: {unactuated: {k: 1e6, d: 50}}
