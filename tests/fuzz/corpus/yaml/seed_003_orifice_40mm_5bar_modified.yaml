# The "modified", stiffer AB_bs_h bearing of docs/STUDIES.md S5 (paper Table 5):
# the 40 mm orifice pad at 5 bar(g) redesigned for a smaller initial film
# thickness. A smaller orifice (0.07 mm instead of 0.10 mm) moves the
# stiffness peak from 7.75 um (25.6 N/um) to 6.1 um (32.5 N/um).
# Use it with the smaller film: bs_h.gap = 6 um per side (k = 32.5 N/um per
# pad, f_air = 154 N) instead of the original 8 um (k = 25.5 N/um, 144 N).
# Coefficients: nanostage.bearings.from_orifice (lumped orifice model of
# docs/PARAMETERS.md: R_o = 20 mm, feed radius 2 mm, one 0.07 mm orifice,
# mu = 1.81e-5 Pa.s, T = 293 K, Cd = 0.8), 41 points on 2-12 um, Richards
# fit RMS residual 0.63 N [D].
kind: bearing
name: orifice_40mm_5bar_modified
source: "lumped orifice model with a 0.07 mm orifice, Richards fit by nanostage.bearings.from_orifice [D]"
model: richards
richards:
  a: 212.57 N
  b: -6.771
  c: -1.387
  d: 5.438
  h_unit: 1 um
valid: [2 um, 12 um]
damping: 300 N.s/m
h_min: 0.5 um
diameter: 40 mm
supply: 5 bar
