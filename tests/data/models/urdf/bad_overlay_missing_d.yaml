elbow:
  unactuated: {k: 10}
