# PPO defaults for drill_env/CurvedSurfaceDrilling-v2, in rl-baselines3-zoo's layout: the keywords
# of stable_baselines3.PPO plus the zoo's extras (policy, normalize, n_timesteps, n_envs).
# At policy_hz 10 a guided episode is ~500 steps (~50 s simulated); the reward is per joule of
# the operator's effort, per second, per hole, with the unfinished work charged at a stop.
policy: MlpPolicy
n_timesteps: 1000000
n_envs: 2
# Observations mix metres, newtons and one-hot phases: normalised, and the reward scaled by its
# running return so that the value function sees numbers near 1 (VecNormalize, saved with the model).
normalize: {norm_obs: true, norm_reward: true}
n_steps: 1024            # per env: 2048 steps (~4 episodes) a rollout with 2 envs
batch_size: 128
n_epochs: 10
gamma: 0.99              # a horizon of ~100 steps (10 s): one reach, one alignment, one hole
gae_lambda: 0.95
learning_rate: 3.0e-4
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs:
  net_arch: {pi: [64, 64], vf: [64, 64]}
  activation_fn: tanh
  # std 0.37 at the start: with the residual action a factor within ~+-30 % of the schedule's
  # value, not a random schedule that drills under the stability boundary.
  log_std_init: -1.0
