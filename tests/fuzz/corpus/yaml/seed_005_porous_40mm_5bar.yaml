# 40 mm porous-carbon aerostatic pad at 5 bar(g): a second bearing type whose
# load-gap curve has a different shape from the orifice pads' (a symmetric
# logistic, d = 1, instead of d ~ 5; stiffness peaks at a smaller gap).
#   a = 280 N: about 45 % of supply pressure x pad area (5e5 Pa x 1.257e-3 m2
#       = 628 N), typical of porous pads' pressure-distribution factor [E]
#   peak stiffness a|c|/4 = 38 N/um [S] Cui et al., Chin. J. Mech. Eng. 31:23
#       (2018): porous ~38 N/um below 6 um gap -> c = -0.543 /um [D]
#   inflection (peak stiffness) at 5 um: b = 5 c = -2.715 [E]
# Loads: 209 N at 3 um, 140 N at 5 um, 17 N at 10 um [D from these numbers].
kind: bearing
name: porous_40mm_5bar
source: "shape [E]; peak stiffness 38 N/um [S] Cui et al. 2018; coefficients [D] from them"
model: richards
richards:
  a: 280 N
  b: -2.715
  c: -0.543
  d: 1
  h_unit: 1 um
valid: [2 um, 12 um]
damping: 300 N.s/m
h_min: 0.5 um
diameter: 40 mm
supply: 5 bar
