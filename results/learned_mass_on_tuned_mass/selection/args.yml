candidates: 3
jobs: 2
people: 300
run: results/learned_mass_on_tuned_mass
