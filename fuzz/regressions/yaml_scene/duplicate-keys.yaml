plants:
  - {name: a, generate: {seed: 1}}
plants: []
