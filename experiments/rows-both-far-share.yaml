# How much of the budget the row planner keeps for the far aisle (issue 36): row.far_aisle_share
# 1 (the default: a far stretch counts as a near one), 0.5 and 0.25, on row-12 with a rail in each
# aisle, 5 trials each, at 30 s of plan duration per metre.
#   build/cli/fruitcover experiment experiments/rows-both-far-share.yaml
#   build/cli/fruitcover report out/rows-both-far-share --out docs/results/rows-both-far-share
scenarios: [row-12-both]
planners:
  - {name: row-far-1, planner: row, options: {set: row.far_aisle_share=1}}
  - {name: row-far-0.5, planner: row, options: {set: row.far_aisle_share=0.5}}
  - {name: row-far-0.25, planner: row, options: {set: row.far_aisle_share=0.25}}
trials: 5
seed: 1
budget_per_metre: 30
jobs: 2
out: ../out/rows-both-far-share
