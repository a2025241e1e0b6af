all: true
guidance: 'on'
jobs: 2
out: results/safety/paper_WH_300
people: 300
policy: paper=baseline
