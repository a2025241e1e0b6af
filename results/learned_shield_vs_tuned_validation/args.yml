first_operator: 20
guidance: both
jobs: 2
operators: 100
out: results/learned_shield_vs_tuned_validation
policies:
- tuned=tuned:results/tuned_damping/schedule.json
- learned_shield=ppo:results/learned_on_tuned_armed_shield/selected/model.zip
reference: tuned
trials: 1
video: false
video_seconds: 40.0
