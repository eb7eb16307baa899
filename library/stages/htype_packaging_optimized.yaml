# Packaging-lithography stage, optimized scheme (Liang et al. 2019, Table 5):
# acting points and bearing-group centres closer to the moving parts' CoMs.
kind: stage
name: htype_packaging_optimized
base: htype_reference
source: "Liang et al., Front. Mech. Eng. 2019, Table 5 [S]"
params:
  drive:
    x: {dz: -5.0 mm}
    y: {dx: 5.0 mm}
  bs_v: {dx: 5.0 mm, dy: -2.0 mm}
  # the modified AB_bs_h bearing: higher stiffness by a slightly smaller
  # initial film thickness (Table 5), 32.5 N/um per pad at 6 um against
  # 25.5 N/um of the original at 8 um
  bs_h: {dy: -2.0 mm, bearing: orifice_40mm_5bar_modified, gap: 6 um}
