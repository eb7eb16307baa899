stifness: 30 N/um
mass: -1 kg
gap: 8
supply: 6 mmm
area: 5 kg
count: 2.5
shape: rond
position: [10 mm, 20 mm]
pads:
  - {x: 1 mm, y: 2 mm}
  - {x: 1 mm, z: 2 mm}
orifice:
  diameter: .inf
  diamter: 1 mm
ratio: 1.5
porous: "no"
label: 12
bearing: 5
