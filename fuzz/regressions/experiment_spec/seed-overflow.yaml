scenarios: [paper-1]
planners: [global]
seed: 4611686018427387904
trials: 5
