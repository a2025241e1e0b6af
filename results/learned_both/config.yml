algo: ppo
env_id: drill_env/CurvedSurfaceDrilling-v2
timesteps: 600000
n_envs: 2
vec_env: SubprocVecEnv
hyperparams:
  policy: MlpPolicy
  normalize:
    norm_obs: true
    norm_reward: true
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
      pi:
      - 64
      - 64
      vf:
      - 64
      - 64
    activation_fn: tanh
    log_std_init: -1.0
env_kwargs:
  guidance: both
  policy_hz: 10
  reward_weights:
    time: 0.5
  safety_limits:
    max_force: 120
    max_speed: 0.4
residual:
  damping_factor: 2.0
  mass_factor: 5.0
  policy_hz: 10.0
  control_mass: false
