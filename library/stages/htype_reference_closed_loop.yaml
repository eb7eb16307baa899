# The reference stage as it is used: base on its 1.5 Hz isolators (docs/STUDIES.md:
# the closed-loop variants keep the isolators), the 150 Hz servo on the
# interferometer-measured x, y and yaw, motors saturating at their peak force.
kind: stage
name: htype_reference_closed_loop
base: htype_reference_isolated
params:
  servo: servo_150hz
