candidates: 1
jobs: 2
people: 300
run: results/learned_on_tuned_f15_t025
