first_seed: 1000000
jobs: 2
operator_model: adaptive
operators: 10
out: results/experiment1
trials: 2
workpiece: cylinder
