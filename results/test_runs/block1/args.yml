allow_uncommitted: false
also_against:
- tuned
change: 'Since block 0: a learned policy joined, PPO on a residual of the tuned schedule
  with its factor bounded to 1.5 (results/learned_on_tuned_f15, 200 000 steps), selected
  on 300 validation people per condition (0 stops in each); two runs before it (factor
  2) failed that check on validation person 1 100 118. The paper''s and the tuned
  schedules are unchanged; nothing was chosen on block 0''s figures. Code since: the
  residual on a tuned base, the study''s retry rule, --also-against, faster tests,
  the tick''s array copies as loops (bit-identical fingerprint).'
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
note: null
operators: 40
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- ppo:results/learned_on_tuned_f15/selected/model.zip
runs: results/test_runs
trials: 1
