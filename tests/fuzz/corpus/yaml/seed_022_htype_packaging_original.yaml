# Packaging-lithography stage, original scheme (Liang et al. 2019, Table 5):
# the acting points and bearing-group centres as first designed. The AB_bs_h
# bearing swap of the optimized scheme comes with the bearing-variants issue.
kind: stage
name: htype_packaging_original
base: htype_reference
source: "Liang et al., Front. Mech. Eng. 2019, Table 5 [S]"
params:
  drive:
    x: {dz: -17.8 mm}
    y: {dx: 10.5 mm}
  bs_v: {dx: 10.2 mm, dy: -3.8 mm}
  bs_h: {dy: -3.8 mm}
