# VMP beside the row planners (issue 36): the VMP peer on row-12 and row-48 at 10 s of plan
# duration per metre, 5 trials each; the other planners' trials are experiments/row-planners.yaml's.
#   build/cli/fruitcover experiment experiments/row-vmp.yaml
#   build/cli/fruitcover report out/row-planners out/row-vmp --out docs/results/row-planners
scenarios: [row-12, row-48]
planners: [vmp]
trials: 5
seed: 1
budget_per_metre: 10
jobs: 1
out: ../out/row-vmp
