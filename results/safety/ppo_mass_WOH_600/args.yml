all: true
guidance: 'off'
jobs: 2
out: results/safety/ppo_mass_WOH_600
people: 600
policy: ppo_mass=ppo:results/learned_mass_on_tuned_mass/selected/model.zip
