# A quiet laboratory: no floor vibration (the ground at rest), the common
# setup of docs/STUDIES.md.
kind: environment
name: quiet
source: "docs/STUDIES.md common setup (no floor vibration) [E]"
vibration:
  preset: none
