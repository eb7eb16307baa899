kind: bearing
  bad: indentation
