# Both aisles with plenty of time on the 48-plant row (issue 36): the row planner, the fixed sweep
# and VMP on row-48-both at 60 s of plan duration per metre, 2 trials each, two at a time.
#   build/cli/fruitcover experiment experiments/rows-both-60-48.yaml
#   build/cli/fruitcover report out/rows-both-60-48 --out docs/results/rows-both-60-48
scenarios: [row-48-both]
planners: [row, sweep, vmp]
trials: 2
seed: 1
budget_per_metre: 60
jobs: 2
out: ../out/rows-both-60-48
