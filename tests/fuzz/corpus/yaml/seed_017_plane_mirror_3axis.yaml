# Three-axis plane-mirror interferometer: two axes 19 mm apart across the
# beam plus a third 19 mm above their midpoint (displacement, yaw and pitch).
kind: interferometer
name: plane_mirror_3axis
base: plane_mirror_2axis
sources:
  layout: "L-shaped three-axis pattern with the two-axis spacing [D]"
axes: 3
