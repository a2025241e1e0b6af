all: true
guidance: 'on'
jobs: 2
out: results/safety/paper_WH_1000
people: 1000
policy: baseline
