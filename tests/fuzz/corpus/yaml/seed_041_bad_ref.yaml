kind: stage
name: tfx_bad_ref
template: single_axis
carriage_mass: 8 kg
pad: tfx_pad_40m
