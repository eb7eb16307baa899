# docs/STUDIES.md S2c/S0, model A of three nonlinear pads with equal rated
# stiffness: the 40 mm orifice pad at 4 bar(g) rated AT its maximum stiffness.
#   rated gap h_r = 8.2593 um (the stiffness peak of the Richards curve) [D]
#   k(h_r) = 19.046 N/um; air load f_air(h_r) = 115.28 N [D]
#   preload: f_air(h_r) = W + P, e.g. W = 20 N carried per pad with a constant
#   (vacuum) preload P = 95.28 N per pad [E]
# linear: its constant-stiffness equivalent at h_r (same force and stiffness);
# set model: linear to swap the nonlinear pad for it.
kind: bearing
name: s2c_orifice_4bar_peak
base: orifice_40mm_4bar
source: "Richards fit of docs/PARAMETERS.md [D]; rated point computed with nanostage.bearings [D]"
linear:
  f0: 115.2752 N
  k0: 19.04614 N/um
  hr: 8.2593 um
