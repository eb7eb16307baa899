kind: stage
name: tfx_bad_template
template: doubel_axis
