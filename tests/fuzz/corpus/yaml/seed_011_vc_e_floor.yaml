# A VC-E floor: 3.12 um/s RMS velocity in every one-third-octave band of
# 1-80 Hz (ASHRAE/BBN criteria [S], docs/PARAMETERS.md), in x, y and z; no ground
# rotation. Velocity PSD V^2/(0.2316 f), 13.6 um/s RMS over the band [D].
kind: environment
name: vc_e_floor
source: "VC-E criterion, ASHRAE / BBN [S]; spectral interpretation [D]"
vibration:
  preset: VC-E
  seed: 1
