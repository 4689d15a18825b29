# VMP on both aisles (issue 36): the VMP peer on row-12-both and row-48-both at 30 s of plan
# duration per metre, 5 trials each; the other planners' trials are experiments/rows-both.yaml's.
#   build/cli/fruitcover experiment experiments/rows-both-vmp.yaml
#   build/cli/fruitcover report out/rows-both out/rows-both-vmp --out docs/results/rows-both
scenarios: [row-12-both, row-48-both]
planners: [vmp]
trials: 5
seed: 1
budget_per_metre: 30
jobs: 2
out: ../out/rows-both-vmp
