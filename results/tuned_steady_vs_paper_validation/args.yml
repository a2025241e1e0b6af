first_operator: 20
guidance: 'on'
jobs: 1
operators: 100
out: results/tuned_steady_vs_paper_validation
policies:
- paper=baseline
- tuned=tuned:results/tuned_damping/schedule.json
reference: null
trials: 1
video: false
video_seconds: 40.0
