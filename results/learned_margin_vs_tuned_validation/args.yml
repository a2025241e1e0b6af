first_operator: 20
guidance: both
jobs: 2
operators: 100
out: results/learned_margin_vs_tuned_validation
policies:
- tuned=tuned:results/tuned_damping/schedule.json
- learned_margin50=ppo:results/learned_on_tuned_margin50/selected/model.zip
reference: tuned
trials: 1
video: false
video_seconds: 40.0
