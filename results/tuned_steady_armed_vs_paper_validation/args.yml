first_operator: 20
guidance: 'on'
jobs: 2
operators: 100
out: results/tuned_steady_armed_vs_paper_validation
policies:
- paper=baseline
- tuned_armed=tuned:results/tuned_damping/WH_steady_armed/best_schedule.json
reference: null
trials: 1
video: false
video_seconds: 40.0
