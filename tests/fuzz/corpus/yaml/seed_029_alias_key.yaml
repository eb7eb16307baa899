kind: bearing
*a : 1
