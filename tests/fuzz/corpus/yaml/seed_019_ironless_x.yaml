# Ironless linear motor for the beam (two share the x force): peak x force
# (beam + slider) * 9.81 m/s2 ~ 300 N, so ~ 200 N each with margin.
kind: motor
name: ironless_x
source: "docs/PARAMETERS.md: peak x force ~ 300 N [D]; force constant 20-60 N/A [E]"
force_constant: 40
peak_force: 250 N
continuous_force: 80 N
