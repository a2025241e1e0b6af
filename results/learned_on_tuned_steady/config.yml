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
      - 30.063928513279308
      - 15.24073456983355
      near_damping:
      - 412.59646072688946
      - 44.60678460184809
      align_damping:
      - 2193.419414010431
      - 57.94927587095518
      drill_damping:
      - 616.8602817355127
      - 93.50459542817653
      retract_damping:
      - 41.3176533953453
      - 77.77099742552149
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
        free: 0.18773423290524635
        near: 1.963549894873543
        align: 0.09524606322232829
        drill: 0.9707201646826319
        retract: 0.3086002698791372
      near_radius: 0.1874138882317794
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
