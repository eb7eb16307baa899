kind: bearing
pads: [1, 2
name: x
