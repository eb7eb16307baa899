kind: bearing
name: "unterminated
