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
  bs_h: {dy: -2.0 mm}
