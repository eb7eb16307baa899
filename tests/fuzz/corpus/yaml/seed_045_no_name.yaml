kind: bearing
stiffness: 1 N/um
