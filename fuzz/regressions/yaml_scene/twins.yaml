plants:
  - {name: a, generate: {seed: 1}}
  - {name: a, generate: {seed: 2}}
