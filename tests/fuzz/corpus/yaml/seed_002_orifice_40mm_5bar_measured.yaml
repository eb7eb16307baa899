# 40 mm orifice pad at 5 bar(g) as a table of load-gap points (PCHIP between
# them, linear outside). The points are computed with the lumped orifice model
# (docs/PARAMETERS.md, Load-gap points): they stand in for a measured curve,
# which the repository does not have. For the table bearing and the fit study.
kind: bearing
name: orifice_40mm_5bar_measured
source: "load-gap points computed with the lumped orifice model at 5 bar(g), docs/PARAMETERS.md, Load-gap points [D]; not measured"
model: table
table:
  h: [3 um, 3.5 um, 4 um, 4.5 um, 5 um, 5.5 um, 6 um, 6.5 um, 7 um, 7.5 um, 8 um, 8.5 um, 9 um, 9.5 um, 10 um, 10.5 um, 11 um, 11.5 um, 12 um, 12.5 um, 13 um, 13.5 um, 14 um, 14.5 um, 15 um]
  F: [211.361 N, 210.719 N, 209.439 N, 207.142 N, 203.398 N, 197.823 N, 190.224 N, 180.691 N, 169.598 N, 157.488 N, 144.935 N, 132.436 N, 120.364 N, 108.966 N, 98.3842 N, 88.6807 N, 79.8635 N, 72.038 N, 65.1752 N, 59.1327 N, 53.7926 N, 49.057 N, 44.844 N, 41.0846 N, 37.7204 N]
valid: [3 um, 15 um]
damping: 300 N.s/m
h_min: 0.5 um
diameter: 40 mm
supply: 5 bar
