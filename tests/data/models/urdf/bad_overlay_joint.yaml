shoulder: {armature: 1}
wrist: {armature: 1}
