elbow: {stiffness: 10}
