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
