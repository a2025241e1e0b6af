first_seed: 3100000
jobs: 2
operator_model: adaptive
operators: 40
out: results/human/experiment1_acceptance
trials: 1
workpiece: cylinder
