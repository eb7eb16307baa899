# A six-DOF 3 + 3 layout (docs/MODEL.md §3.3): a three-axis x interferometer gives
# x, θz (X1, X2 side by side) and θy (X3 above); a two-axis y interferometer
# rolled 90° about its beam puts Y1, Y2 one above the other (y, θx); one
# vertical axis Z1 gives z. Positions are R's axis at the mirror relative to
# the operating point.
kind: sensor_layout
name: layout_3p3
source: "the 3 + 3 layout of docs/INTERFEROMETERS.md §6, with library products [D]"
interferometers:
  - {name: ifm_x, product: plane_mirror_3axis, beam: +x, position: [-150 mm, 0 mm, 0 mm], distance: 200 mm,
     channels: [X1, X2, X3], mirror_half: [150 mm, 40 mm]}
  - {name: ifm_y, product: plane_mirror_2axis, beam: +y, roll: 90 deg, position: [0 mm, -150 mm, 0 mm],
     distance: 200 mm, channels: [Y1, Y2], mirror_half: [150 mm, 40 mm]}
  - {name: ifm_z, product: plane_mirror_1axis, beam: +z, position: [50 mm, 50 mm, -80 mm], distance: 100 mm,
     channels: [Z1], mirror_half: [100 mm, 100 mm]}
dofs: [x, y, z, thx, thy, thz]
