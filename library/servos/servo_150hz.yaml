# Servo for the H-type reference stage: 150 Hz crossover on x, y and yaw,
# 45 deg phase margin, integrator a decade below the crossover, continuous
# controller on the interferometer-measured position (docs/SERVO.md).
kind: servo
name: servo_150hz
source: "air-bearing lithography stages run 50-300 Hz position loops on their interferometers [E]; the rule of docs/SERVO.md for a rigid body [D]"
mode: continuous
measured: interferometers
bandwidth: 150 Hz
phase_margin: 45 deg
integrator_ratio: 10
settle_window: 10 nm
# The loops drive the beam (x, yaw) or the slider (y) but read the slider
# through the interferometers: the slider's yaw on AB_bs_h (240.6 Hz, 0.9 %
# damping, docs/LINEAR_ANALYSIS.md mode 5; ~270 Hz with the stiffer modified
# bearing of S5) and its x mode against the beam (577.5 Hz, mode 13; ~615 Hz
# modified) are non-collocated and lightly damped, and the y beams' Abbe arm
# (the slider's x position) couples the yaw into y. Each axis gets a wide
# notch there (wide, so that the design factors of S1-S5 may move the modes),
# and the yaw loop a lower crossover (docs/SERVO.md).
axes:
  x:
    notches: [{frequency: 600 Hz, zeta_z: 0.01, zeta_p: 0.6}]
  y:
    notches: [{frequency: 255 Hz, zeta_z: 0.01, zeta_p: 0.3}]
  thz:
    bandwidth: 50 Hz
    notches: [{frequency: 255 Hz, zeta_z: 0.005, zeta_p: 0.5}]
