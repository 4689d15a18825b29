# The paper's protocol (REFERENCE.md §7) on the three scenes of Table I only: 20 trials x
# {combined, global} x 120 s of plan duration on the shared worlds of scenarios 1 and 2 and our
# scenario-3 world. The instance targets of issue 14 are stated on these scenes; the generated
# paper-1..3 are in paper-protocol.yaml.
#   build/cli/fruitcover experiment experiments/protocol-shared-worlds.yaml
#   build/cli/fruitcover report out/protocol-shared-worlds
scenarios:
  - {name: world14, world: ../../shared/gazebo/worlds/world14.world, base: static}
  - {name: world19, world: ../../shared/gazebo/worlds/world19.world, base: gantry}
  - {name: scenario3, world: ../worlds/scenario3.world, base: gantry}
planners: [combined, global]
trials: 20
seed: 1
budget: 120
model_paths: [../../shared/gazebo/models]
jobs: 2
out: ../out/protocol-shared-worlds
