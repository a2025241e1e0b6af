all: false
guidance: 'on'
jobs: 2
out: results/tuned_damping/WH_steady_armed/safety
people: 1000
policy: trial285=tuned:results/tuned_damping/WH_steady_armed/candidates/trial0285.json
