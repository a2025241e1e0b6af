candidates: 2
jobs: 2
people: 600
run: results/learned_on_tuned_margin50
