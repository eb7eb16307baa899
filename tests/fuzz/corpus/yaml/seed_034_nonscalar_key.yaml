kind: bearing
? [a, b]
: 1
