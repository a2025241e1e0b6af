algo: ppo
checkpoint_freq: 10000
compare: []
env_kwargs:
- control_mass=true
- 'reward_weights={time: 0.5}'
eval_episodes: 5
eval_freq: 20000
held_out: 0
hyperparams: null
n_envs: 1
n_trials: 20
optimize: false
out: runs/pilot/residual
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
timesteps: 100000
torch_threads: 1
vec_env: auto
verbose: 0
