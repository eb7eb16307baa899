# docs/STUDIES.md S2c/S0, model C of three nonlinear pads with equal rated
# stiffness: the second bearing type (porous 40 mm, 5 bar(g)), rated on the
# falling branch.
#   rated gap h_r = 8.2407 um (stiffness peak 38 N/um is at 5 um) [D]
#   k(h_r) = 19.046 N/um (= model A's); f_air(h_r) = 41.112 N [D]
#   preload: W = 20 N per pad with a constant preload P = 21.11 N [E]
kind: bearing
name: s2c_porous_5bar
base: porous_40mm_5bar
source: "porous_40mm_5bar [E/D]; rated point computed with nanostage.bearings [D]"
linear:
  f0: 41.1123 N
  k0: 19.04614 N/um
  hr: 8.2407 um
