# 40 mm circular single-orifice aerostatic pad at 6 bar(g): the Richards fit
# of docs/PARAMETERS.md [D] (lumped orifice/film model: R_o = 20 mm, one 0.10 mm
# orifice, feed radius 2 mm, mu = 1.81e-5 Pa.s, T = 293 K), valid 3-15 um.
kind: bearing
name: orifice_40mm_6bar
source: "Richards fit of the lumped orifice model, docs/PARAMETERS.md, Aerostatic bearing pads [D]"
model: richards
richards:
  a: 261.21 N
  b: -6.895
  c: -1.180
  d: 5.795
  h_unit: 1 um
valid: [3 um, 15 um]
# squeeze-film damping per pad: disc formula falls above the squeeze-number
# crossover; 1e2-1e3 N.s/m at 100-300 Hz modes (docs/PARAMETERS.md [D])
damping: 300 N.s/m
h_min: 0.5 um
diameter: 40 mm
supply: 6 bar
