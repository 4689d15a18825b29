# The 120-plant glasshouse row (59.5 m) on the rail base (issue 18): one trial each of the combined
# and the global planner with 10 s of plan duration per metre (600 s), run side by side.
#   build/cli/fruitcover experiment experiments/row-120.yaml && build/cli/fruitcover report out/row-120
scenarios: [row-120]
planners: [combined, global]
trials: 1
seed: 1
budget_per_metre: 10
jobs: 2
out: ../out/row-120
