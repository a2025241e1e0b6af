# rl-baselines3-zoo's hyperparameter file for the residual PPO policy (keyed by env id, as the zoo
# reads it with --conf-file): the hyperparameters of agents/hyperparams/ppo.yml (tests/agents/test_zoo.py
# checks that the two agree), in the zoo's spelling, and the project's parts the zoo takes by name:
#
#   python -m rl_zoo3.train --algo ppo --env drill_env/CurvedSurfaceDrilling-v2 --gym-packages drill_env \
#       --conf-file agents/hyperparams/ppo_zoo.yml --eval-freq -1 --num-threads 1 --seed 0 \
#       --env-kwargs control_mass:True policy_hz:10 "reward_weights:{'time': 0.5}" \
#       "safety_limits:{'max_force': 120, 'max_speed': 0.4}"
#
# The env keywords stay on the command line: the zoo's --env-kwargs replaces a file's env_kwargs
# whole, it does not merge them. The callbacks' frequencies are the reference run's
# (results/learned/command.txt: validation every 40 000 steps on 10 people, checkpoints every 20 000).
drill_env/CurvedSurfaceDrilling-v2:
  policy: MlpPolicy
  n_timesteps: 1000000
  n_envs: 2
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # The zoo evaluates a policy_kwargs string as Python (torch.nn is in scope as nn).
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-1.0)"
  # The action scales the paper's schedule (agents/policies/residual.py): policy_hz and control_mass are read
  # from the env, the factors are agents.train's --residual-factor and --residual-mass-factor.
  env_wrapper:
    - agents.training.zoo.ResidualAction: {damping_factor: 2.0, mass_factor: 5.0}
  callback:
    - agents.training.zoo.RunRecord
    - agents.training.zoo.TrainingMetrics
    - agents.training.zoo.Checkpoints: {every: 20000}
    - agents.training.zoo.Validation: {every: 40000, n_eval_episodes: 10}
