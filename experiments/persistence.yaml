# Trials that give up (issue 35, item 13): the planners with `persist` (the default) and with the
# paper's rule (persist off, failed goals tried again at once), side by side, on the 12-plant
# gantry scene of the authors' plant model (84 fruits, 3 x 4 plants). docs/reliability.md has the
# figures; the glasshouse row of the same plants is persistence-row.yaml.
#   build/cli/fruitcover experiment experiments/persistence.yaml
#   build/cli/fruitcover report out/persistence
scenarios:
  - {name: gantry12, world: ../worlds/gantry12.world, base: gantry}
planners:
  - combined
  - global
  - name: combined-paper-rule
    planner: combined
    options: {set: [global_planner.persist=false, global_planner.failed_goal_steps=0]}
  - name: global-paper-rule
    planner: global
    options: {set: [global_planner.persist=false, global_planner.failed_goal_steps=0]}
trials: 10
seed: 1
budget: 120
model_paths: [../../shared/gazebo/models]
jobs: 2
out: ../out/persistence
