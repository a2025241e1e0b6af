all: false
guidance: 'on'
jobs: 2
out: results/tuned_damping/WH_steady/safety
people: 1000
policy: trial397=tuned:results/tuned_damping/WH_steady/candidates/trial0397.json
