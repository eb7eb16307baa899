kind: bearing
loop: &L [1, *L]
