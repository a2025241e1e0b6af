all: true
guidance: 'on'
jobs: 2
out: results/safety/ppo_shield_WH_1000
people: 1000
policy: ppo=ppo:results/learned_on_tuned_armed_shield/selected/model.zip
