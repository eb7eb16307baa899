# a valid pad for the test schema
stiffness: 30 N/um
mass: 0.2 kg
gap: 8 um
supply: 6 bar
count: 4
shape: round
position: [10 mm, -20 mm, 0]
pads:
  - {x: 1 mm, y: 2 mm}
  - {x: 3 mm, y: 4 mm}
orifice:
  diameter: 0.1 mm
ratio: 0.5
porous: false
