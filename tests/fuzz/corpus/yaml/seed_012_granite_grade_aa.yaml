# Grade AA granite surface plate: flatness tolerance (40 + D^2/25) 1e-6 in,
# D the diagonal in inches (ASME B89.3.7 / GGG-P-463c [S], docs/PARAMETERS.md):
# 1.9 um over 600 x 450 mm, 1.3 um over 300 x 300 mm. The tolerance follows
# from the surface the spec is attached to. Random isotropic error with a
# power-law PSD (exponent 2) from the surface size down to 10 mm [E].
kind: flatness
name: granite_grade_aa
source: "tolerance formula ASME B89.3.7 [S]; spectrum shape and lambda_min [E]"
map: random
grade: AA
lambda_min: 10 mm
exponent: 2
seed: 1
