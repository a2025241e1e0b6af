allow_uncommitted: false
also_against:
- tuned
change: 'Since block 1: the learned policy is the selected model of the run with time
  weight 0.25 (results/learned_on_tuned_f15_t025), chosen on validation people only
  (300 per condition without a stop; paired against the tuned schedule on 100 validation
  people, results/learned_vs_tuned_validation); the mass extension''s schedules (results/tuned_mass/schedule.json,
  studies on training people, 300-person safety checks on validation people) are added;
  new code: the learners'' vector env (OverlappedVecEnv) and the search space approach_mass;
  the env, the people and the evaluation are unchanged'
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
note: null
operators: 40
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- ppo:results/learned_on_tuned_f15_t025/selected/model.zip
- tuned_mass=tuned:results/tuned_mass/schedule.json
runs: results/test_runs
trials: 1
