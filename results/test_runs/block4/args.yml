allow_uncommitted: false
also_against:
- tuned
- tuned_mass
change: 'Since block 3: the tuned schedule without guidance is trial 178 of a new
  study (results/tuned_damping/WOH_armed: the reach and the near zone, with the near
  zone split by the tip''s height above the target, the schedule family''s contact
  law, new code), selected on 300 validation people without a stop; a first study
  of the law (results/tuned_damping/WOH_contact) had its candidates rejected on validation
  force stops. With guidance the tuned schedule is unchanged (trial 109); the learned
  policies and the mass extension''s schedules are unchanged. Everything was chosen
  on training and validation people only; nothing was chosen on block 3''s figures.
  Other new code since block 3 (no policy here uses it): ResidualSpec.floor_phases,
  agents.replay, agents.floor_model; the env, the people and the evaluation are unchanged'
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
note: null
operators: 150
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- ppo:results/learned_on_tuned_f15_t025/selected/model.zip
- tuned_mass=tuned:results/tuned_mass/schedule.json
- ppo_mass=ppo:results/learned_mass_on_tuned_mass/selected/model.zip
runs: results/test_runs
trials: 1
