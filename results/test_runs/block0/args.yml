allow_uncommitted: false
change: null
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
operators: 40
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
runs: results/test_runs
trials: 1
