elbow: {unactuated: {k: 1, d: 1}, armature: 2}
