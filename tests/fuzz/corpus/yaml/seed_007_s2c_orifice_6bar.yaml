# docs/STUDIES.md S2c/S0, model B of three nonlinear pads with equal rated
# stiffness: the 40 mm orifice pad at 6 bar(g), rated on the falling branch.
#   rated gap h_r = 10.8715 um (stiffness peak 31.6 N/um is at 7.33 um) [D]
#   k(h_r) = 19.046 N/um (= model A's); f_air(h_r) = 93.784 N [D]
#   preload: W = 20 N per pad with a constant preload P = 73.78 N [E]
kind: bearing
name: s2c_orifice_6bar
base: orifice_40mm_6bar
source: "Richards fit of docs/PARAMETERS.md [D]; rated point computed with nanostage.bearings [D]"
linear:
  f0: 93.7837 N
  k0: 19.04614 N/um
  hr: 10.8715 um
