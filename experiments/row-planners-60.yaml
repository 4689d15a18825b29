# The row planners with more time per metre (issue 36): the row planner, the fixed sweep, and the
# combined and global planners on the 12-plant row (5.9 m, rail base), 5 trials each, at 60 s of
# plan duration per metre; the 10 s/m trials are experiments/row-planners.yaml.
#   build/cli/fruitcover experiment experiments/row-planners-60.yaml
#   build/cli/fruitcover report out/row-planners-60 --out docs/results/row-planners-60
scenarios: [row-12]
planners: [row, sweep, combined, global]
trials: 5
seed: 1
budget_per_metre: 60
jobs: 2
out: ../out/row-planners-60
