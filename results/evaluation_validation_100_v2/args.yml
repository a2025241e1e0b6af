first_operator: 20
guidance: both
jobs: 2
operators: 100
out: results/evaluation_validation_100_v2
policies:
- baseline
- tuned:results/tuned/best_schedule.json
- ppo:results/learned/best/best_model.zip
reference: null
trials: 1
video: false
video_seconds: 40.0
