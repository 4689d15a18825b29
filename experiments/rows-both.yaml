# Both aisles (issue 36): the row planner, the fixed sweep and the combined planner on the 12- and
# 48-plant rows with a rail in each aisle (row-N-both, a 30 s change of aisle), 5 trials each, at
# 30 s of plan duration per metre.
#   build/cli/fruitcover experiment experiments/rows-both.yaml
#   build/cli/fruitcover report out/rows-both --out docs/results/rows-both
scenarios: [row-12-both, row-48-both]
planners: [row, sweep, combined]
trials: 5
seed: 1
budget_per_metre: 30
jobs: 2
out: ../out/rows-both
