first_operator: 20
guidance: both
jobs: 2
operators: 100
out: results/learned_vs_tuned_validation
policies:
- tuned=tuned:results/tuned_damping/schedule.json
- learned_f15=ppo:results/learned_on_tuned_f15/selected/model.zip
- learned_t025=ppo:results/learned_on_tuned_f15_t025/selected/model.zip
reference: tuned
trials: 1
video: false
video_seconds: 40.0
