# a spring on a joint that moves nothing: refused, not frozen
jaw_joint: {unactuated: {k: 1e5, d: 10}}
