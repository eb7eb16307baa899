# The paper's scan-step-scan (Liang et al. 2019, section 3.1): scan along x at
# 250 mm/s with a_max 9.81 m/s2, step along y with a_max 6.03 m/s2 and v_max
# 400 mm/s, scan back. Lengths are not printed in the paper: scan 100 mm, step
# 40 mm (long enough to reach 400 mm/s), rests of 0.1 s (docs/MODEL.md §4.1).
kind: trajectory
name: scan_step_scan
source: "Liang et al., Front. Mech. Eng. 2019, section 3.1 [S]; lengths docs/MODEL.md §4.1"
settle: 0.5 s
segments:
  - {kind: dwell, duration: 0.1 s}
  - {kind: move, axis: x, distance: 100 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: scan}
  - {kind: move, axis: y, distance: 40 mm, vmax: 400 mm/s, amax: 6.03 m/s2, role: step}
  - {kind: dwell, duration: 0.5 s}
  - {kind: move, axis: x, distance: -100 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: scan}
  - {kind: dwell, duration: 0.1 s}
