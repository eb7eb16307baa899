# Servo for htype_paper: each axis's crossover and notch from the crossover
# rule of docs/SERVO.md §4.1 on this stage's own modes (nanostage.study_loop,
# the linear model of `nanostage modes htype_paper`), never from the studies:
#   1. the plant of each loop, base isolated as the closed loop runs it (x:
#      the x motors' sum to e_x; y: the y motor to e_y; θz: the x motors'
#      difference to e_θz), the other loops open;
#   2. f1 = its lowest resonance above 30 Hz that lifts it 6 dB or more above
#      its rigid-body line (below 30 Hz: the isolators and the AB_bb_h
#      carrier's 12.2 Hz flexure yaw, inside every loop's bandwidth);
#   3. crossover f1/4 rounded down to 5 Hz, 45 deg phase margin, integrator
#      a decade below; one notch at f1 (zeta_z 0.01, zeta_p 0.3);
#   4. accepted: SISO phase margin >= 30 deg, gain margin >= 6 dB.
# This stage (isolated):
#   x:  f1 = 382.6 Hz, the slider pitching against x (slider θy 50 %, x 27 %),
#       seen at the chuck 95 mm above its CoM -> 95 Hz; PM 44.5 deg, GM 7.2 dB
#   y:  f1 = 272.6 Hz, the beam's y mode on AB_bb_h, which the y motor's
#       reaction (stator on the beam) drives -> 65 Hz; PM 44.9 deg, GM 15.0 dB
#       (clamped the lowest is 458.3 Hz, the slider's roll)
#   θz: f1 = 405.1 Hz, the slider's yaw on the AB_bs_h pads -> 100 Hz;
#       PM 44.7 deg, GM 7.8 dB
# servo_150hz, tuned to htype_reference, has GM -7.4 dB on x (the 382 Hz mode
# outside its 600 Hz notch) and -1.9 dB on θz here and touches down on AB_bs_v
# at t = 0.108 s.
kind: servo
name: servo_paper
source: "the crossover rule of docs/SERVO.md §4.1 on the modes of htype_paper [D]"
mode: continuous
measured: interferometers
bandwidth: 95 Hz
phase_margin: 45 deg
integrator_ratio: 10
settle_window: 10 nm
axes:
  x:
    bandwidth: 95 Hz
    notches: [{frequency: 383 Hz, zeta_z: 0.01, zeta_p: 0.3}]
  y:
    bandwidth: 65 Hz
    notches: [{frequency: 273 Hz, zeta_z: 0.01, zeta_p: 0.3}]
  thz:
    bandwidth: 100 Hz
    notches: [{frequency: 405 Hz, zeta_z: 0.01, zeta_p: 0.3}]
