# Two-axis plane-mirror interferometer (10719A/10721A class): two parallel
# measurement axes 19 mm apart, for a displacement and a yaw (eq. 17's D_b).
kind: interferometer
name: plane_mirror_2axis
base: plane_mirror_1axis
sources:
  beam_spacing: "docs/PARAMETERS.md, Interferometers: two-axis 10719A/10721A class, parallel axes offset 19 mm [S] Agilent Laser and Optics manual"
axes: 2
beam_spacing: 19 mm
