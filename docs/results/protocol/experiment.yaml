# fruitcover experiment (written by `fruitcover experiment`; a rerun resumes when it matches)
scenarios:
  - name: "world14"
    world: "/work/shared/gazebo/worlds/world14.world"
    base: static
  - name: "world19"
    world: "/work/shared/gazebo/worlds/world19.world"
    base: gantry
  - name: "scenario3"
    world: "/work/main/worlds/scenario3.world"
    base: gantry
  - name: "paper-1"
  - name: "paper-2"
  - name: "paper-3"
planners:
  - name: "combined"
    planner: combined
  - name: "global"
    planner: global
trials: 20
seed: 1
budget: 120
arm: ur5
model_paths:
  - "/work/shared/gazebo/models"
