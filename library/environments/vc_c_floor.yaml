# A VC-C floor: 12.5 um/s RMS velocity in every one-third-octave band of
# 1-80 Hz (ASHRAE/BBN criteria [S], docs/PARAMETERS.md), in x, y and z; no ground
# rotation. Interpretation (docs/GENERATORS.md): velocity PSD V^2/(0.2316 f),
# 54.4 um/s RMS over the whole band.
kind: environment
name: vc_c_floor
source: "VC-C criterion, ASHRAE / BBN [S]; spectral interpretation [D]"
vibration:
  preset: VC-C
  seed: 1
