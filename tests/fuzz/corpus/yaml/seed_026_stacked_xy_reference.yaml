# A stacked XY air-bearing stage built like the H-type reference: a 25 kg x
# carriage on the base plane and a base rail, a 10 kg y carriage on the x
# carriage's top plane and a rail on it, 40 mm orifice pads throughout, one
# motor per axis through its group's CoM (every offset zero), base clamped.
# The 2+1 interferometer layout comes with the interferometer templates.
kind: stage
name: stacked_xy_reference
template: stacked_xy
sources:
  masses: "x carriage 25 kg (aluminium 0.4 x 0.5 x 0.08 m), y carriage 10 kg (0.3 x 0.3 x 0.06 m), granite base 600 kg [D]"
  inertia: "solid boxes of those dimensions [D]"
  bearings: "40 mm orifice pads at 5 bar, Richards fit of docs/PARAMETERS.md [D]"
  preloads: "vacuum preloads 100 N (x) and 120 N (y) per pad, pads near their maximum stiffness (7-9 um) [E]"
  side: "opposed side pads with an 8 um film per side, as the H-type's AB_bs_h [E]"
params:
  base:
    mount: clamped
    mass: 600 kg
    inertia: [30.0 kg.m2, 52.0 kg.m2, 78.0 kg.m2]
    isolator: pneumatic_1p5hz
  x_carriage:
    mass: 25 kg
    inertia: [0.53 kg.m2, 0.35 kg.m2, 0.85 kg.m2]
    com_z: 40 mm
    top_z: 80 mm
  y_carriage:
    mass: 10 kg
    inertia: [0.078 kg.m2, 0.078 kg.m2, 0.15 kg.m2]
    com_z: 110 mm
  x_vertical: {bearing: orifice_40mm_5bar, preload: 100 N}
  x_side: {bearing: orifice_40mm_5bar, gap: 8 um}
  y_vertical: {bearing: orifice_40mm_5bar, preload: 120 N}
  y_side: {bearing: orifice_40mm_5bar, gap: 8 um}
  drive:
    x: {motor: ironless_x}
    y: {motor: ironless_y}
  trajectory: scan_step_scan
