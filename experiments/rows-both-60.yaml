# Both aisles with plenty of time (issue 36): the row planner, the fixed sweep, the combined
# planner and VMP on row-12-both at 60 s of plan duration per metre, 5 trials each;
# experiments/rows-both-60-48.yaml has row-48-both.
#   build/cli/fruitcover experiment experiments/rows-both-60.yaml
#   build/cli/fruitcover report out/rows-both-60 --out docs/results/rows-both-60
# With row-48-both too (not in the committed report): run experiments/rows-both-60-48.yaml and add
# out/rows-both-60-48 to the report's folders.
scenarios: [row-12-both]
planners: [row, sweep, combined, vmp]
trials: 5
seed: 1
budget_per_metre: 60
jobs: 2
out: ../out/rows-both-60
