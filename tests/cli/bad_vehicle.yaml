mu: 1.0
mass: 3.0
