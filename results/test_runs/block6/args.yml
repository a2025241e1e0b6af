allow_uncommitted: false
also_against:
- tuned
- tuned_mass
change: 'Since block 5, following the ledger''s notes after it (what block 5 showed:
  the tuned schedule''s free-motion damping falling with speed, and a gate of 300
  validation people that passes stop rates of about 0.3 %): (1) the safety gate plays
  1000 validation people per condition (agents.evaluation.safety.SAFETY_PEOPLE; 0
  of 1000 bounds a rate below 0.3 %). (2) The tuned schedule with guidance is new:
  trial 397 of results/tuned_damping/WH_steady, a study in the new space damping_steady
  (no free-motion speed law), -17.1 % on training people, 0 stops in 1000 validation
  people with guidance, -12.8 % against the paper''s on 100 other validation people
  (results/tuned_steady_vs_paper_validation); without guidance it is trial 178 as
  in blocks 4-5, which completed 1000 validation people without a stop (results/safety/tuned_WOH_1000).
  (3) No damping-only learned policy is in this block: the shielded residual trained
  on the new base (results/learned_on_tuned_steady) had its three best checkpoints
  each stop one validation person with guidance within the 1000-person gate, and block
  5''s learned policy stopped 1 of 1000 validation people with guidance (results/safety/ppo_shield_WH_1000).
  (4) The mass extension (tuned_mass, ppo_mass) is unchanged and passed only the 300-person
  gate of its time. All chosen on training and validation people; nothing on block
  5''s figures. New code: the space damping_steady and the gate''s default; the env,
  the people and the evaluation are unchanged.'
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
