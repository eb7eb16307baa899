# A scan and its return on x only, for single-axis slides: the x moves of
# scan_step_scan (250 mm/s, 9.81 m/s2, 100 mm) with a 0.5 s dwell between
# them in place of the y step.
kind: trajectory
name: single_axis_scan
source: "the x scans of scan_step_scan (Liang et al., Front. Mech. Eng. 2019, section 3.1 [S]; lengths docs/MODEL.md §4.1)"
settle: 0.5 s
segments:
  - {kind: dwell, duration: 0.1 s}
  - {kind: move, axis: x, distance: 100 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: scan}
  - {kind: dwell, duration: 0.5 s}
  - {kind: move, axis: x, distance: -100 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: scan}
  - {kind: dwell, duration: 0.1 s}
