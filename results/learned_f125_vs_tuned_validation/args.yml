first_operator: 20
guidance: both
jobs: 2
operators: 100
out: results/learned_f125_vs_tuned_validation
policies:
- tuned=tuned:results/tuned_damping/schedule.json
- learned_f125=ppo:results/learned_on_tuned_armed_f125/selected/model.zip
reference: tuned
trials: 1
video: false
video_seconds: 40.0
