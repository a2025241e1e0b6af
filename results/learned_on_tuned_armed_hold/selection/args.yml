candidates: 3
jobs: 2
people: 1000
run: results/learned_on_tuned_armed_hold
