kind: bearing
name: a
mass: 1 kg
name: b
