# The paper's protocol (REFERENCE.md §7): 20 trials x {combined, global} x 120 s of plan duration,
# on the shared worlds of scenarios 1 and 2, our scenario-3 world, and the generated paper-1..3.
#   build/cli/fruitcover experiment experiments/paper-protocol.yaml
#   build/cli/fruitcover report out/protocol
# Relative paths are taken from this file's folder; the shared data sits beside the checkout.
scenarios:
  - {name: world14, world: ../../shared/gazebo/worlds/world14.world, base: static}
  - {name: world19, world: ../../shared/gazebo/worlds/world19.world, base: gantry}
  - {name: scenario3, world: ../worlds/scenario3.world, base: gantry}
  - paper-1
  - paper-2
  - paper-3
planners: [combined, global]
trials: 20
seed: 1
budget: 120
model_paths: [../../shared/gazebo/models]
jobs: 2
out: ../out/protocol
