# The row planners side by side (issue 36): the row planner, the fixed sweep, and the combined and
# global planners on the generated rows of 12 and 48 plants (5.9 and 23.9 m) on the rail base the rows ask for,
# 5 trials each, with 10 s of plan duration per metre of row (59 and 239 s).
#   build/cli/fruitcover experiment experiments/row-planners.yaml
#   build/cli/fruitcover report out/row-planners --out docs/results/row-planners
# The 120-plant row is experiments/row-planners-120.yaml.
scenarios: [row-12, row-48]
planners: [row, sweep, combined, global]
trials: 5
seed: 1
budget_per_metre: 10
jobs: 2
out: ../out/row-planners
