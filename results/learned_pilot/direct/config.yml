algo: ppo
env_id: drill_env/CurvedSurfaceDrilling-v0
timesteps: 100000
n_envs: 1
vec_env: DummyVecEnv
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
  control_mass: true
  reward_weights:
    time: 0.5
residual: null
