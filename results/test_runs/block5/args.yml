allow_uncommitted: false
also_against:
- tuned
- tuned_mass
change: 'Since block 4: the learned policy (ppo) is a new model, PPO on a residual
  of the tuned schedule (results/tuned_damping/schedule.json, unchanged) with a speed
  shield (new code, ResidualSpec.speed_shield: above 0.25 m/s of tip speed the factors
  may raise the schedule but not lower it), factor 1.5, time weight 0.25, the training
  margins of the 50 N^2 run, 400 000 steps (results/learned_on_tuned_armed_shield);
  selected on validation people only: its best checkpoint by validation return (400
  000 steps) stopped validation person 1 100 074 without guidance on oscillation and
  was rejected, the next (320 000) completed 300 per condition without a stop; paired
  against the tuned schedule on 100 validation people per condition (results/learned_shield_vs_tuned_validation)
  before this block was drawn. A run with the factor bounded to 1.25 (results/learned_on_tuned_armed_f125)
  also passed the safety check but was level with the tuned schedule on those validation
  people and is not in this block. The paper''s, the tuned and the mass extension''s
  schedules and the mass model are unchanged; nothing was chosen on block 4''s figures.
  Other new code since block 4: drill_env.step_split (the bench''s split of an env
  step); the env, the people and the evaluation are unchanged'
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
note: null
operators: 150
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- ppo:results/learned_on_tuned_armed_shield/selected/model.zip
- tuned_mass=tuned:results/tuned_mass/schedule.json
- ppo_mass=ppo:results/learned_mass_on_tuned_mass/selected/model.zip
runs: results/test_runs
trials: 1
