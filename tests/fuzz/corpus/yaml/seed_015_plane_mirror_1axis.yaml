# Single-axis plane-mirror interferometer (double pass, 10706B class): the
# measurement beam meets the mirror twice, 12.7 mm apart.
kind: interferometer
name: plane_mirror_1axis
sources:
  pass_spacing: "docs/PARAMETERS.md, Interferometers: pass spacing of a plane-mirror interferometer ~12.7 mm [E]"
  beam_diameter: "docs/PARAMETERS.md: 6 mm beam [S] Agilent 5530 guide"
  L_n: "aperture to the cube corner's image, about half the optic's 50 mm body [D]"
axes: 1
pass_spacing: 12.7 mm
L_n: 25 mm
beam_diameter: 6 mm
