# The longest row from both aisles (issue 36): row-120-both (59.5 m, a rail in each aisle, a 30 s
# change of aisle counted in plan duration) at 10 s of plan duration per metre, the row planner
# (with and without row.near_aisle_need: `row-share-alone` is the pacing before it), the fixed
# sweep, VMP and the combined planner, 2 trials each, two at a time.
#   build/cli/fruitcover experiment experiments/rows-both-120.yaml
#   build/cli/fruitcover report out/rows-both-120 --out docs/results/rows-both-120
scenarios: [row-120-both]
planners:
  - row
  - {name: row-share-alone, planner: row, options: {set: row.near_aisle_need=0}}
  - sweep
  - vmp
  - combined
trials: 2
seed: 1
budget_per_metre: 10
jobs: 2
out: ../out/rows-both-120
