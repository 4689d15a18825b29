# The row planners side by side on the 120-plant row (59.5 m, issue 36): the row planner, the fixed
# sweep, and the combined and global planners on the rail base (the scene asks for it), 2 trials each, with 10 s of plan
# duration per metre of row (600 s).
#   build/cli/fruitcover experiment experiments/row-planners-120.yaml
#   build/cli/fruitcover report out/row-planners out/row-planners-120 --out docs/results/row-planners
scenarios: [row-120]
planners: [row, sweep, combined, global]
trials: 2
seed: 1
budget_per_metre: 10
jobs: 2
out: ../out/row-planners-120
