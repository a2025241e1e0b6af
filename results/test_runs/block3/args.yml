allow_uncommitted: false
also_against:
- tuned
- tuned_mass
change: 'Since block 2: a learned policy with the virtual mass joined (ppo_mass: PPO
  on a residual of the mass extension''s schedule results/tuned_mass/schedule.json
  with control_mass, damping and mass factors in [1/1.5, 1.5], time weight 0.25, 400
  000 steps, results/learned_mass_on_tuned_mass), selected on validation people only
  (its best checkpoint by validation return, 240 000 steps, stopped validation person
  1 100 009 without guidance on the force limit and was rejected; the next, 320 000
  steps, completed 300 per condition without a stop); the other four policies are
  unchanged and nothing was chosen on block 2''s figures. This block has 150 people
  per condition instead of 40: at 40 the instability difference''s CI was about +-0.1
  N^2 wide in every block, too wide to show the bound of 0.01 N^2 asked either way;
  the size was set for that width, before this block was drawn, and changes no policy.
  New code: the residual on a schedule with masses, the schedules'' ramp and action
  maps on plain floats (the same actions to the bit), the bench''s tick-alone figure;
  the env, the people and the evaluation are unchanged'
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
