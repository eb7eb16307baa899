kind: bearing
name: [tfx
