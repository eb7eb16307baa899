# Ironless linear motor for the slider: peak y force slider * 9.81 m/s2 ~ 100 N.
kind: motor
name: ironless_y
source: "docs/PARAMETERS.md: peak y force ~ 100 N [D]; force constant 20-60 N/A [E]"
force_constant: 30
peak_force: 150 N
continuous_force: 50 N
