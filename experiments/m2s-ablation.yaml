# 3D Move to See ablation (issue 6): threshold x step length on world19 (scenario 2, ceiling gantry),
# the combined planner with parallax matching, and the global planner alone for reference.
#   build/cli/fruitcover experiment experiments/m2s-ablation.yaml && build/cli/fruitcover report out/m2s-ablation
scenarios:
  - {name: world19, world: ../../shared/gazebo/worlds/world19.world, base: gantry}
planners:
  - global
  - {name: t0.25-s0.03, planner: combined, options: {m2s-threshold: 0.25, m2s-step: 0.03}}
  - {name: t0.25-s0.05, planner: combined, options: {m2s-threshold: 0.25, m2s-step: 0.05}}
  - {name: t0.25-s0.08, planner: combined, options: {m2s-threshold: 0.25, m2s-step: 0.08}}
  - {name: t0.5-s0.03, planner: combined, options: {m2s-threshold: 0.5, m2s-step: 0.03}}
  - {name: t0.5-s0.05, planner: combined, options: {m2s-threshold: 0.5, m2s-step: 0.05}}
  - {name: t0.5-s0.08, planner: combined, options: {m2s-threshold: 0.5, m2s-step: 0.08}}
  - {name: t1-s0.03, planner: combined, options: {m2s-threshold: 1, m2s-step: 0.03}}
  - {name: t1-s0.05, planner: combined, options: {m2s-threshold: 1, m2s-step: 0.05}}
  - {name: t1-s0.08, planner: combined, options: {m2s-threshold: 1, m2s-step: 0.08}}
trials: 6
seed: 1
budget: 120
model_paths: [../../shared/gazebo/models]
jobs: 2
out: ../out/m2s-ablation
