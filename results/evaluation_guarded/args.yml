first_operator: 0
guidance: 'on'
jobs: 2
operators: 20
out: results/evaluation_guarded
policies:
- baseline
- tuned:results/tuned/best_schedule.json
- ppo:results/learned/best/best_model.zip
- guarded:baseline
- guarded:tuned:results/tuned/best_schedule.json
- guarded:ppo:results/learned/best/best_model.zip
reference: null
trials: 2
video: false
video_seconds: 40.0
