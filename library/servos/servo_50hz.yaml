# Servo for the H-type reference stage: 50 Hz crossover on x, y and yaw,
# 45 deg phase margin, integrator a decade below the crossover, continuous
# controller on the interferometer-measured position (docs/SERVO.md).
kind: servo
name: servo_50hz
source: "air-bearing lithography stages run 50-300 Hz position loops on their interferometers [E]; the rule of docs/SERVO.md for a rigid body [D]"
mode: continuous
measured: interferometers
bandwidth: 50 Hz
phase_margin: 45 deg
integrator_ratio: 10
settle_window: 10 nm
# The yaw loop runs the beam through the x motors but reads the slider, whose
# yaw on AB_bs_h is a 240.6 Hz mode with 0.9 % damping (docs/LINEAR_ANALYSIS.md,
# mode 5), and the x loop sees the slider-x mode at 577.5 Hz (mode 13): both
# non-collocated, so each axis gets a notch there (the yaw crossover is 50 Hz here too).
axes:
  x:
    notches: [{frequency: 577 Hz, zeta_z: 0.02, zeta_p: 0.3}]
  thz:
    bandwidth: 50 Hz
    notches: [{frequency: 240 Hz, zeta_z: 0.01, zeta_p: 0.3}]
