allow_uncommitted: false
also_against:
- tuned
- tuned_mass
change: 'Since block 6, following the ledger''s two notes after it: (1) the tuned
  schedule with guidance is new: trial 285 of results/tuned_damping/WH_steady_armed,
  a study in the space damping_steady_armed (no free-motion speed law, the ramp into
  the near zone at most 0.3 s), made after the look at block 6 on training people
  (-21.6 %), 0 stops in 1000 validation people with guidance (largest force 101.5
  N), -23.7 % (-25.0 to -22.4 %) against the paper''s on 100 other validation people
  (results/tuned_steady_armed_vs_paper_validation); without guidance it is trial 178
  as in blocks 4-6 (results/tuned_damping/schedule.json, from tuning.combine). (2)
  No damping-only learned policy is in this block: the shielded residual on the new
  base (results/learned_on_tuned_armed_near) had its checkpoints of 280 000 and 200
  000 steps each stop one validation person with guidance on oscillation within the
  1000-person gate (700 and 950 people played); that of 240 000 steps was still in
  its check when this run started. (3) The mass extension (tuned_mass, ppo_mass) is
  unchanged. All chosen on training and validation people. New code since block 6:
  the space damping_steady_armed, agents.replay''s report of the sheet''s force (no
  effect on an episode); the env, the people and the evaluation are unchanged.'
guidance: both
jobs: 2
ledger: results/test_ledger.jsonl
note: null
operators: 150
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- tuned_mass=tuned:results/tuned_mass/schedule.json
- ppo_mass=ppo:results/learned_mass_on_tuned_mass/selected/model.zip
runs: results/test_runs
trials: 1
