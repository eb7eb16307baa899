# A quiet laboratory: no floor vibration (the ground at rest), the common
# setup of STUDIES.md.
kind: environment
name: quiet
source: "STUDIES.md common setup (no floor vibration) [E]"
vibration:
  preset: none
