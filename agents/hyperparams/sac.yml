# SAC defaults for drill_env/CurvedSurfaceDrilling-v2, in rl-baselines3-zoo's layout (see ppo.yml).
# One gradient step per env step: on two CPU cores SAC trains several times slower than PPO.
policy: MlpPolicy
n_timesteps: 300000
n_envs: 1
# Observations normalised (their units differ by orders of magnitude); the reward is not: the
# replay buffer keeps raw rewards and a running scale would change their meaning over the run.
normalize: {norm_obs: true, norm_reward: false}
learning_rate: 3.0e-4
buffer_size: 300000
learning_starts: 5000    # ten episodes of the untrained policy first
batch_size: 256
tau: 0.005
gamma: 0.99
train_freq: 1
gradient_steps: 1
ent_coef: auto
policy_kwargs:
  net_arch: [256, 256]
