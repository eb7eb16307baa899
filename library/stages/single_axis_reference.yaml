# A single-axis air-bearing slide built like the H-type reference: a 15 kg
# carriage on four vacuum-preloaded 40 mm orifice pads and two opposed side
# pad pairs on a rail, one ironless motor through the CoM (every offset zero),
# base clamped to the ground, one x interferometer on it.
kind: stage
name: single_axis_reference
template: single_axis
sources:
  masses: "carriage 15 kg: an aluminium carriage 0.3 x 0.25 x 0.08 m; granite base 0.9 x 0.6 x 0.2 m, 400 kg [D]"
  inertia: "solid boxes of those dimensions [D]"
  bearings: "40 mm orifice pads at 5 bar, Richards fit of docs/PARAMETERS.md [D]"
  preloads: "vacuum preload 100 N per pad, so the pads run near their maximum stiffness (7-9 um) like the H-type's [E]"
  side: "opposed pads with an 8 um film per side, as the H-type's AB_bs_h [E]"
  metrology: "the H-type's X channel (htype_reference): a 10706B-class plane-mirror interferometer on the base (docs/PARAMETERS.md [S]); beam at the operating point's height and through its y, so there is no Abbe arm [D]; mirror on the carriage's -x side, 250 mm long (the carriage's width) [D]; aperture 250 mm before it, beyond the 100 mm scan [D]"
params:
  base:
    mount: clamped
    mass: 400 kg
    inertia: [13.3 kg.m2, 28.3 kg.m2, 39.0 kg.m2]
    isolator: pneumatic_1p5hz
  carriage:
    mass: 15 kg
    inertia: [0.086 kg.m2, 0.12 kg.m2, 0.19 kg.m2]
    com_z: 50 mm
  vertical: {bearing: orifice_40mm_5bar, preload: 100 N, pad_dx: 110 mm, pad_dy: 90 mm}
  side: {bearing: orifice_40mm_5bar, gap: 8 um, rail_half_width: 40 mm, pad_dx: 90 mm}
  drive: {motor: ironless_x}
  metrology:
    x: {interferometer: plane_mirror_1axis, distance: 250 mm, mirror_offset: 150 mm, mirror_length: 250 mm,
        mirror_height: 30 mm, dy: 0 mm, dz: 0 mm}
  trajectory: single_axis_scan
