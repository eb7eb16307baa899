# An ideally flat guide: no flatness error (the studies' default).
kind: flatness
name: flat
source: "ideal reference"
map: none
