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
  reward_weights:
    time: 0.25
  safety_limits:
    max_force: 120
    max_speed: 0.4
    oscillation_power: 50
residual:
  damping_factor: 1.5
  mass_factor: 5.0
  policy_hz: 10.0
  control_mass: false
  base:
    parameters:
      free_damping:
      - 30.305453752294056
      - 15.493463463494322
      near_damping:
      - 508.79817886230927
      - 46.37661766518334
      align_damping:
      - 559.7688358225269
      - 57.81006772547332
      drill_damping:
      - 719.221461195227
      - 80.04827902636534
      retract_damping:
      - 475.4997633388004
      - 63.10114045385328
      near_damping_without_guidance:
      - 1000.0
      - 20.0
      near_air_damping_without_guidance:
      - 1000.0
      - 20.0
      near_contact_height: 0.0
      near_contact_time: 0.0
      near_contact_ramp_time: 0.0
      ramp_times:
        free: 0.28257721632759486
        near: 0.23262374197146113
        align: 0.07978890843940194
        drill: 0.9039142840067115
        retract: 0.2644805594005046
      near_radius: 0.09028242275197534
      virtual_mass: null
      free_speed_gain: 0.0
      free_damping_floor: 30.0
    parameters_without_guidance:
      free_damping:
      - 65.41361182060358
      - 4.141273527744243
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
      - 780.9996732621647
      - 27.80974200459597
      near_air_damping_without_guidance:
      - 588.2730498817867
      - 37.538953294132
      near_contact_height: 0.003648301947913091
      near_contact_time: 0.33116611142561575
      near_contact_ramp_time: 0.16842249155335495
      ramp_times:
        free: 0.40785290422166043
        near: 0.831718888388117
        align: 1.0
        drill: 1.0
        retract: 1.0
      near_radius: 0.1301401624119897
      virtual_mass: null
      free_speed_gain: 0.0
      free_damping_floor: 30.0
    source: results/tuned_damping/schedule.json
  floor_phases: []
  speed_shield: 0.25
  hold_phases:
  - near
  - align
