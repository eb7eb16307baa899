kind: bearing
---
kind: motor
