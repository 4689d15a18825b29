# Trials that give up (issue 35, item 13): the planners with `persist` (the default) and with the
# paper's rule (persist off, failed goals tried again at once), side by side, on a glasshouse row
# of the authors' plant model: 40 plants every 0.5 m (280 fruits), rail base, 10 s of plan
# duration per metre of row (195 s). docs/reliability.md has the figures.
#   build/cli/fruitcover experiment experiments/persistence-row.yaml
#   build/cli/fruitcover report out/persistence-row
scenarios:
  - {name: shared-row-40, world: ../worlds/shared-row-40.yaml, base: rail}
planners:
  - combined
  - global
  - name: combined-paper-rule
    planner: combined
    options: {set: [global_planner.persist=false, global_planner.failed_goal_steps=0]}
  - name: global-paper-rule
    planner: global
    options: {set: [global_planner.persist=false, global_planner.failed_goal_steps=0]}
trials: 3
seed: 1
budget_per_metre: 10
model_paths: [../../shared/gazebo/models]
jobs: 2
out: ../out/persistence-row
