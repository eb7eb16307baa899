kind: bearing
name: tfx_bad_values
stifness: 30 N/um
gap: 8 mmm
supply: 5 kg
orifice:
  diamter: 0.1 mm
