kind: bearing
name: tfx_missing_base
base: tfx_nope
