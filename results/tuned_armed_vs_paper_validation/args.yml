first_operator: 20
guidance: 'off'
jobs: 2
operators: 100
out: results/tuned_armed_vs_paper_validation
policies:
- paper=baseline
- tuned=tuned:results/tuned_damping/schedule.json
reference: null
trials: 1
video: false
video_seconds: 40.0
