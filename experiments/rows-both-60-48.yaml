# Both aisles with plenty of time on the 48-plant row (issue 36): the row planner, the fixed sweep
# and VMP on row-48-both at 60 s of plan duration per metre, 2 trials each (a row planner trial
# takes about 10 minutes of wall time); reported with experiments/rows-both-60.yaml's.
#   build/cli/fruitcover experiment experiments/rows-both-60-48.yaml
scenarios: [row-48-both]
planners: [row, sweep, vmp]
trials: 2
seed: 1
budget_per_metre: 60
jobs: 1
out: ../out/rows-both-60-48
