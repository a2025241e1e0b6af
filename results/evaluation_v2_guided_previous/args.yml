first_operator: 0
guidance: 'on'
jobs: 2
operators: 20
out: results/evaluation
policies:
- baseline
- tuned:results/tuned/best_schedule.json
- ppo:results/learned/best/best_model.zip
reference: null
trials: 2
video: true
video_seconds: 40.0
