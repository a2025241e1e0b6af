candidates: 1
jobs: 2
people: 300
run: results/learned_both
