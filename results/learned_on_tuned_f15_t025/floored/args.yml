algo: ppo
model: results/learned_on_tuned_f15_t025/selected/model.zip
out: results/learned_on_tuned_f15_t025/floored
phases:
- align
- drill
