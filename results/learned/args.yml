algo: ppo
checkpoint_freq: 20000
compare:
- tuned:results/tuned/best_schedule.json
env_kwargs:
- control_mass=true
- policy_hz=10
- 'reward_weights={time: 0.5}'
- 'safety_limits={max_force: 120, max_speed: 0.4}'
eval_episodes: 10
eval_freq: 40000
held_out: 20
hyperparams: null
n_envs: 2
n_trials: 20
optimize: false
out: results/learned
progress_bar: false
pruner: median
residual: true
residual_factor: 2.0
residual_mass_factor: 5.0
resume: false
sampler: tpe
seed: 0
storage: null
study_name: drill-learn-ppo
timesteps: 800000
torch_threads: 1
vec_env: auto
verbose: 1
