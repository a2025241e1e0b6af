all: true
guidance: 'on'
jobs: 2
out: results/safety/tuned_WH_1000
people: 1000
policy: tuned=tuned:results/tuned_damping/schedule.json
