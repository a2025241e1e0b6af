algo: ppo
checkpoint_freq: 20000
compare: []
env_kwargs:
- guidance=both
- policy_hz=10
- 'reward_weights={time: 0.25}'
- 'safety_limits={max_force: 120, max_speed: 0.4, oscillation_power: 50}'
eval_episodes: 12
eval_freq: 40000
held_out: 0
hyperparams: null
n_envs: 2
n_trials: 20
optimize: false
out: results/learned_on_tuned_armed_hold
progress_bar: false
pruner: median
residual: true
residual_base: results/tuned_damping/schedule.json
residual_factor: 1.5
residual_floor_phases: []
residual_hold_phases:
- near
- align
residual_mass_factor: 5.0
residual_speed_shield: 0.25
resume: false
sampler: tpe
seed: 0
storage: null
study_name: drill-learn-ppo
timesteps: 400000
torch_threads: 1
vec_env: auto
verbose: 1
