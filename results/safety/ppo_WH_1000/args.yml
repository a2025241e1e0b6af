all: true
guidance: 'on'
jobs: 2
out: results/safety/ppo_WH_1000
people: 1000
policy: ppo=ppo:results/learned_on_tuned_f15_t025/selected/model.zip
