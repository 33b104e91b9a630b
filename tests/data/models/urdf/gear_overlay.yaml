# the gear of gear.urdf on a spring: its mimic freezes with it in the rigid model
ja: {unactuated: {k: 1.0e4, d: 10}}
