enqueue:
- results/tuned/best_schedule.json
enqueued:
- align_rotational: 3.9729372534683436
  align_translational: 301.81079319790285
  drill_rotational: 2.204001229428343
  drill_translational: 1316.732413769488
  free_damping_floor: 45.162633194918826
  free_rotational: 2.2609002582988094
  free_speed_gain: 22.430583670172684
  free_translational: 97.71625128770539
  near_radius: 0.07604961406250416
  near_rotational: 2.265361962612862
  near_translational: 398.6799388536004
  ramp_align: 1.8984493686303965
  ramp_drill: 0.6656488793609705
  ramp_free: 0.6954620343056841
  ramp_near: 0.4307102192818755
  ramp_retract: 1.7274402477496733
  retract_rotational: 12.498846725541453
  retract_translational: 35.76172551716842
guidance: true
held_out: 0
max_time_increase: 0.05
n_jobs: 1
n_trials: 120
objectives: effort
operators: 10
out: results/tuned_damping/WH
pruner: median
sampler: tpe
seed: 0
space: damping
storage: null
study_name: drill-schedule-damping-WH
