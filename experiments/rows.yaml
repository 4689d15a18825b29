# Glasshouse rows on the rail base (issue 18): the combined and the global planner on the generated
# rows of 12 and 48 plants (6 and 24 m), 3 trials each, with 10 s of plan duration per metre of row
# (60 and 240 s), so that rows of every length get the same care per metre.
#   build/cli/fruitcover experiment experiments/rows.yaml && build/cli/fruitcover report out/rows
# The 120-plant row (60 m, 600 s a trial) is experiments/row-120.yaml.
scenarios: [row-12, row-48]
planners: [combined, global]
trials: 3
seed: 1
budget_per_metre: 10
jobs: 2
out: ../out/rows
