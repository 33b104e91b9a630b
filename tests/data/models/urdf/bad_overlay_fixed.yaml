flange: {armature: 1}
