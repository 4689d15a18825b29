# Red fruit among yellow and green distractor fruits (two per plant, never ground truth): the
# combined planner on the generated paper-3 layout with distractors, 10 trials x 120 s. No fruit
# instance may sit on a distractor: every instance must match a red fruit.
#   build/cli/fruitcover experiment experiments/distractors.yaml
scenarios: [paper-3-distractors]
planners: [combined]
trials: 10
seed: 1
budget: 120
jobs: 2
out: ../out/distractors
