# The reference stage with its base on four 1.5 Hz pneumatic isolators
# (docs/STUDIES.md S4 and the closed-loop variants).
kind: stage
name: htype_reference_isolated
base: htype_reference
params:
  base:
    mount: isolated
