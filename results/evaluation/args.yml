first_operator: 0
guidance: both
jobs: 2
operators: 10
out: results/evaluation
policies:
- baseline
- tuned:results/tuned_damping/schedule.json
- ppo:results/learned_on_tuned_armed_shield/selected/model.zip
reference: null
trials: 1
video: true
video_seconds: 40.0
