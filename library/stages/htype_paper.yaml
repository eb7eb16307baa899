# The H-type stage as the paper describes it (Liang et al., Front. Mech. Eng.
# 2019, §2.1, Figs. 1-2), beside htype_reference, which a designer made
# symmetric on purpose. What the paper states is marked [S], what its figures
# show [F], engineering estimates [E] (docs/PARAMETERS.md, "The paper-faithful
# stage"). The differences that matter for the studies are the geometric
# couplings the paper's findings rely on:
#   - the slider carries a micro-motion stage (§2.1), so its CoM sits well above
#     the beam's; the x-moving part's CoM (beam + carrier + slider), from which
#     Δz_Fx is measured (§3.1.1), lies between the two;
#   - the y motor's stator (its magnet track) is on the beam (§2.1: the slider
#     is driven "on the beam"), on the beam's top: its reaction goes into the
#     beam and through AB_bb_h's flexure, and its mass lifts the beam's CoM
#     above the mid-height of the beam's y guide faces;
#   - AB_bs_h runs against those faces (§2.1), so its pads sit at the faces'
#     mid-height: 15 mm below the beam's CoM and 55 mm below the slider's;
#   - the x motors act at the beam's CoM height, below the x-moving part's CoM
#     (Δz_Fx < 0, as in the paper's Table 5 original);
#   - the four AB_bs_h pads (§2.1) sit near the slider's y ends, which sets the
#     yaw guidance between beam and slider.
# The base is on its isolators in the paper (§2.1); it is clamped here for the
# open-loop studies (open loop on isolators drifts by millimetres: nothing
# holds the 1.5 Hz base modes), and every study's closed-loop variant puts it
# back on its isolators (study.CLOSED) -- except on this stage, where the
# library servos, tuned to the reference's slider modes, touch down
# (docs/STUDIES.md, "Two instances").
kind: stage
name: htype_paper
template: htype
sources:
  layout: "Liang et al., Front. Mech. Eng. 2019, §2.1 and Figs. 1-2: base, beam on two x motors, slider on one y motor; AB_bb_v1/v2 two pads each along x (magnet preload), AB_bb_h six pads on a flexure-hinged carrier (magnet), AB_bs_v four pads (vacuum), AB_bs_h four opposed pads on the beam's y guide faces [S]"
  range: "200 mm travel (§2.1) [S]: a 300 mm slider over 200 mm of y travel needs ~0.8 m between the x motors (beam 0.8 m, motors at y = ±400 mm) [E]"
  masses: "the paper gives none: base as htype_reference (docs/PARAMETERS.md, Stage bodies) [E]; beam 20 kg = 14 kg box beam 0.8 x 0.12 x 0.12 m (CoM at its mid-height, 60 mm) + 4 kg y-motor magnet track on its top (CoM 135 mm) + 2 kg x-motor forcers at the ends (60 mm) [E]; slider 14 kg = 10 kg slider frame (CoM 90 mm: side plates at the beam's faces, top plate over the beam) + 4 kg micro-motion stage and chuck (§2.1: 'a micro-motion stage is usually attached to the slider'; CoM 180 mm) [E]"
  beam_com: "(14 x 60 + 4 x 135 + 2 x 60) / 20 = 75 mm above the guide plane [E]"
  slider_com: "(10 kg x 90 mm + 4 kg x 180 mm) / 14 kg = 115.7 mm -> 115 mm above the guide plane [E]"
  slider_inertia: "frame 0.3 x 0.3 x 0.12 m box, 10 kg at 25 mm below the CoM; micro stage 0.2 x 0.2 x 0.06 m, 4 kg at 65 mm above: Ixx = Iyy = 0.087 + 0.006 + 0.014 + 0.017 = 0.124 kg.m2, Izz = 0.150 + 0.027 = 0.177 kg.m2 [E]"
  bs_h_height: "AB_bs_h runs on the beam's y guide faces (§2.1), the sides of the box beam; its pads are at the faces' mid-height, 60 mm: 15 mm below the beam's CoM (the magnet track on top) and 55 mm below the slider's: bs_h.dz = 60 - 115 = -55 mm [E]"
  bs_h_yaw: "four AB_bs_h pads (§2.1), two on each face, 40 mm pads near the ends of the 300 mm slider: y = ±100 mm (the reference has ±60 mm) [E]; they carry the beam-slider yaw guidance"
  drive_x: "x motors at the beam's ends at the beam's CoM height (75 mm, so they do not pitch the beam alone); the x-moving part's CoM (beam 20 kg at 75, carrier 2 kg at 75, slider 14 kg at 115) is at 90.6 mm: Δz_Fx = 75 - 90.6 = -15.6 mm (the paper's Table 5 original has -17.8 mm) [E]"
  drive_y: "y motor's forcer under the slider's top plate over the magnet track on the beam's top, 135 mm: Δz_Fy = 135 - 115 = +20 mm; centred in x (Δx_Fy = 0) [E]; the studies sweep both. Stator on the beam (§2.1: the slider translates on the beam), so the reaction goes into the beam [S]"
  bb_v_spread: "AB_bb_v1/v2 pads at x = ±80 mm: they sit under the beam's end blocks, which carry the x motors' forcers and are wider than the 120 mm beam [E]. The first estimate, ±50 mm under the beam itself, touches down (AB_bb_v1, t = 0.10 s) once the x motors act 10 mm above the x-moving part's CoM: the pitch moment of the x force on the beam's short pad base; a designer would widen it"
  bearings: "40 mm orifice pads at 5 bar, preloads as htype_reference (docs/PARAMETERS.md) [E]"
  operating_point: "top of the micro-motion stage's chuck, 210 mm above the guide plane: 95 mm above the slider's CoM [E]"
  metrology: "the paper's 2 + 1 layout (Fig. 1, eq. 17) as htype_reference, beams at the operating point's height [D]"
  base: "on isolators in the paper (§2.1) [S]; clamped for the open-loop studies, isolated in their closed-loop variants (1.5 Hz pneumatic) [E]"
params:
  base:
    mount: clamped
    mass: 800 kg
    inertia: [70.8 kg.m2, 100.2 kg.m2, 162.7 kg.m2]
    isolator: pneumatic_1p5hz
  beam:
    mass: 20 kg
    inertia: [1.09 kg.m2, 0.048 kg.m2, 1.09 kg.m2]
    com_z: 75 mm
    half_width: 60 mm
  carrier:
    mass: 2 kg
    inertia: [1.5e-3 kg.m2, 7.7e-3 kg.m2, 7.1e-3 kg.m2]
    y: -450 mm
  slider:
    mass: 14 kg
    inertia: [0.124 kg.m2, 0.124 kg.m2, 0.177 kg.m2]
    com_z: 115 mm
  flexure:
    rot_stiffness: [2e4 N.m/rad, 2e4 N.m/rad, 1e4 N.m/rad]
    damping_ratio: 0.015
  bb_v: {bearing: orifice_40mm_5bar, preload: 100 N, magnet_gap: 1 mm, pad_dx: 80 mm}
  bb_h: {bearing: orifice_40mm_5bar, preload: 120 N, magnet_gap: 1 mm}
  bs_v: {bearing: orifice_40mm_5bar, preload: 120 N}
  bs_h: {bearing: orifice_40mm_5bar, gap: 8 um, dz: -55 mm, pad_dy: 100 mm}
  drive:
    x: {dz: -15.6 mm, stator: ground}
    y: {dx: 0 mm, dz: 20 mm, stator: beam}
  operating_point: {dz: 95 mm}
  metrology:
    x: {interferometer: plane_mirror_1axis, distance: 250 mm, mirror_offset: 150 mm, mirror_length: 300 mm,
        mirror_height: 30 mm, dy: 0 mm, dz: 0 mm}
    y: {interferometer: plane_mirror_2axis, distance: 650 mm, mirror_offset: 150 mm, mirror_length: 300 mm,
        mirror_height: 30 mm, dx: 0 mm, dz: 0 mm}
  trajectory: scan_step_scan
