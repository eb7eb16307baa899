# The H-type reference stage: designed as a good stage designer would
# (docs/STUDIES.md, "The reference stage"): symmetric, every studied offset zero,
# flexure at the carrier's CoM with 1.5 % structural damping, bearing groups
# at their bodies' CoMs, isolator preloads balancing the nominal pose. The
# base is clamped to the ground (the studies' common setup); see
# htype_reference_isolated for the base on its isolators.
kind: stage
name: htype_reference
template: htype
sources:
  masses: "docs/PARAMETERS.md, Stage bodies: beam 15-25 kg, slider 8-15 kg, granite base 430-810 kg [E]"
  inertia: "solid boxes: beam 0.12 x 0.8 x 0.12 m, slider 0.3 x 0.3 x 0.1 m, carrier 0.2 x 0.05 x 0.08 m, base 1.2 x 1.0 x 0.25 m [D]"
  bearings: "40 mm orifice pads at 5 bar, Richards fit of docs/PARAMETERS.md [D]"
  preloads: "magnet and vacuum preloads chosen so the pads run near their maximum stiffness (7-9 um) [E]"
  flexure: "rotational hinge ~1e4 N.m/rad about z, stiff elsewhere; structural damping 1-2 % (docs/STUDIES.md) [E]"
  metrology: "the paper's 2 + 1 layout (Fig. 1, eq. 17): 10706B/10721A-class plane-mirror interferometers on the base (docs/PARAMETERS.md [S]); beams at the operating point's height and through its x and y, so the nominal layout has no Abbe arm [D]; 300 mm mirrors on the slider (its size) [D]; the y interferometer beyond the beam's -y end [D]"
params:
  base:
    mount: clamped
    mass: 800 kg
    inertia: [70.8 kg.m2, 100.2 kg.m2, 162.7 kg.m2]
    isolator: pneumatic_1p5hz
  beam:
    mass: 20 kg
    inertia: [1.09 kg.m2, 0.048 kg.m2, 1.09 kg.m2]
    com_z: 60 mm
    half_width: 60 mm
  carrier:
    mass: 2 kg
    inertia: [1.5e-3 kg.m2, 7.7e-3 kg.m2, 7.1e-3 kg.m2]
    y: -450 mm
  slider:
    mass: 12 kg
    inertia: [0.10 kg.m2, 0.10 kg.m2, 0.18 kg.m2]
    com_z: 60 mm
  flexure:
    rot_stiffness: [2e4 N.m/rad, 2e4 N.m/rad, 1e4 N.m/rad]
    damping_ratio: 0.015
  bb_v: {bearing: orifice_40mm_5bar, preload: 100 N, magnet_gap: 1 mm}
  bb_h: {bearing: orifice_40mm_5bar, preload: 120 N, magnet_gap: 1 mm}
  bs_v: {bearing: orifice_40mm_5bar, preload: 120 N}
  bs_h: {bearing: orifice_40mm_5bar, gap: 8 um}
  metrology:
    x: {interferometer: plane_mirror_1axis, distance: 250 mm, mirror_offset: 150 mm, mirror_length: 300 mm,
        mirror_height: 30 mm, dy: 0 mm, dz: 0 mm}
    y: {interferometer: plane_mirror_2axis, distance: 650 mm, mirror_offset: 150 mm, mirror_length: 300 mm,
        mirror_height: 30 mm, dx: 0 mm, dz: 0 mm}
  trajectory: scan_step_scan
