algo: ppo
env_id: drill_env/CurvedSurfaceDrilling-v2
timesteps: 400000
n_envs: 2
vec_env: OverlappedVecEnv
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
  control_mass: true
  reward_weights:
    time: 0.25
  safety_limits:
    max_force: 120
    max_speed: 0.4
residual:
  damping_factor: 1.5
  mass_factor: 1.5
  policy_hz: 10.0
  control_mass: true
  base:
    parameters:
      free_damping:
      - 192.81126463555378
      - 16.427298927956528
      near_damping:
      - 192.94347379475857
      - 44.133398587216305
      align_damping:
      - 355.44184308622954
      - 26.84374429200363
      drill_damping:
      - 643.6510064256682
      - 5.444622337278249
      retract_damping:
      - 488.0905341940906
      - 3.4514720883581993
      near_damping_without_guidance:
      - 1000.0
      - 20.0
      ramp_times:
        free: 1.6354937254720836
        near: 0.4551523434879572
        align: 1.7127204456761933
        drill: 1.9160247336375533
        retract: 1.8783736164714564
      near_radius: 0.17122383714538142
      virtual_mass:
        free:
        - 18.225627415203142
        - 6.707280732194766
        near:
        - 20.43263813424057
        - 1.107066284179107
        align:
        - 12.669650784710232
        - 1.2409945405381901
        drill:
        - 60.124877339916345
        - 5.48269479582194
        retract:
        - 11.270813917094042
        - 11.974181143160392
      free_speed_gain: 421.80094698950296
      free_damping_floor: 30.5963235529442
    parameters_without_guidance:
      free_damping:
      - 73.60917332522659
      - 3.2826257991363805
      near_damping:
      - 600.0
      - 20.0
      align_damping:
      - 1000.0
      - 20.0
      drill_damping:
      - 1000.0
      - 20.0
      retract_damping:
      - 1000.0
      - 20.0
      near_damping_without_guidance:
      - 636.3526468418291
      - 33.07135953629864
      ramp_times:
        free: 0.4297330843563135
        near: 1.146130006615428
        align: 1.0
        drill: 1.0
        retract: 1.0
      near_radius: 0.1147830243911968
      virtual_mass:
        free:
        - 71.18701233645832
        - 15.389020369531204
        near:
        - 44.897146241643135
        - 6.353366871810997
        align:
        - 50.0
        - 10.0
        drill:
        - 50.0
        - 10.0
        retract:
        - 50.0
        - 10.0
      free_speed_gain: 0.0
      free_damping_floor: 30.0
    source: results/tuned_mass/schedule.json
