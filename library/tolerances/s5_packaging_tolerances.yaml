# The packaging-lithography stage of S5 (optimized scheme, Liang et al. 2019,
# Table 5) as built: each offset of Table 5 within ±1 mm of its design value
# (uniform: a shop's tolerance band), and the three guide surfaces of the
# motion planes each with a lapped-guide flatness error of 0.05-0.35 um
# peak-to-valley (the waviness of guide_0p5um_wavy, its PV sampled). The
# specification is the paper's (section 2.1): within 0.5 s after the step,
# |mean| of the positioning error < 20 nm and its largest std < 35 nm, on
# e_x and e_y; as is and with the static-balance value removed (an
# interferometer zeroed at rest). Which tolerance decides the yield?
#   nanostage mc s5_packaging_tolerances -o out/mc_s5   (N = 8: 80 runs; -n 16: 160)
kind: tolerances
name: s5_packaging_tolerances
stage: htype_packaging_optimized
source: "offsets: Liang et al., Front. Mech. Eng. 2019, Table 5 [S]; ±1 mm and the flatness band [E]"
parameters:
  drive.x.dz: {dist: uniform, half_width: 1 mm}
  drive.y.dx: {dist: uniform, half_width: 1 mm}
  bs_v.dx: {dist: uniform, half_width: 1 mm}
  bs_v.dy: {dist: uniform, half_width: 1 mm}
  bs_h.dy: {dist: uniform, half_width: 1 mm}
  flatness.bs_xy.tolerance: {component: guide_0p5um_wavy, dist: uniform, nominal: 0.2 um, half_width: 0.15 um}
  flatness.bs_x.tolerance: {component: guide_0p5um_wavy, dist: uniform, nominal: 0.2 um, half_width: 0.15 um}
  flatness.bm_y.tolerance: {component: guide_0p5um_wavy, dist: uniform, nominal: 0.2 um, half_width: 0.15 um}
metrics:
  pe_mean: {signals: [e_x, e_y], group: PE, stat: mean, reduce: maxabs}
  pe_mean_sb_removed: {signals: [e_x, e_y], group: PE0, stat: mean, reduce: maxabs}
  pe_std: {signals: [e_x, e_y], group: PE, stat: std, reduce: max}
specifications:
  as_is:
    - {metric: pe_mean, op: "<", limit: 20 nm}
    - {metric: pe_std, op: "<", limit: 35 nm}
  sb_removed:
    - {metric: pe_mean_sb_removed, op: "<", limit: 20 nm}
    - {metric: pe_std, op: "<", limit: 35 nm}
sampling: {n: 8, seed: 1, method: sobol}
