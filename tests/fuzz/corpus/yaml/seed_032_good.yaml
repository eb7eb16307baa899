# every scalar form load_yaml resolves
name: tfx_good
kind: bearing
gap: 5 um
count: 12
neg: -3.5
small: 1e-6
big: .inf
nbig: -.inf
nan: .nan
yes: true
no: false
nothing: null
tilde: ~
empty:
quoted: "12"
single: 'true'
hex: 0x1F
list: [1, 2.5, {a: b}]
anchor: &A {x: 1 mm, y: 2 mm}
alias: *A
block:
  - one
  - two
nested:
  deeper:
    deepest: 3 bar
