kind: bearing
mass: *nowhere
