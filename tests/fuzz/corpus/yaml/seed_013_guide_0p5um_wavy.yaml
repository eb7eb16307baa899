# A lapped guide with 0.5 um peak-to-valley flatness error made of 20-60 mm
# waviness (docs/PARAMETERS.md: waviness wavelengths 10-100 mm, amplitudes
# 0.05-0.3 um [E]; air-bearing guides < 1 um over 200 mm [S] PI).
# Random field, flat PSD (exponent 0) between 1/60 mm and 1/20 mm.
kind: flatness
name: guide_0p5um_wavy
source: "docs/PARAMETERS.md Guide flatness [S]/[E]"
map: random
tolerance: 0.5 um
lambda_min: 20 mm
lambda_max: 60 mm
exponent: 0
seed: 2
