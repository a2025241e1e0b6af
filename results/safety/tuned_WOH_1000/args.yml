all: false
guidance: 'off'
jobs: 1
out: results/safety/tuned_WOH_1000
people: 1000
policy: tuned:results/tuned_damping/schedule.json
