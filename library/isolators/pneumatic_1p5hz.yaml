# Pneumatic isolator with levelling valve: natural frequency 1-2 Hz,
# amplification at resonance 3-10 (damping ratio 0.05-0.18).
kind: isolator
name: pneumatic_1p5hz
source: "Newport, pneumatic isolator design [S]; damping ratio from amplification 3-10 [D] (docs/PARAMETERS.md)"
frequency_z: 1.5 Hz
frequency_xy: 1.5 Hz
damping_ratio: 0.1
