first_seed: 900400
jobs: 2
operator_model: adaptive
operators: 100
out: results/human/experiment1_validation_v2
trials: 1
workpiece: cylinder
