candidates: 4
enqueue:
- results/tuned_damping/WH/best_schedule.json
enqueued:
- align_rotational: 9.193680652465302
  align_translational: 101.45318186444906
  drill_rotational: 6.227138865901856
  drill_translational: 898.4096980814238
  free_rotational: 12.07360087722985
  free_translational: 144.80132110074732
  near_radius: 0.08045543936307101
  near_rotational: 10.900687893225001
  near_translational: 207.53292237012855
  ramp_align: 1.3447119865211687
  ramp_drill: 1.4798599110731336
  ramp_free: 0.013907926581957386
  ramp_near: 1.0945818409559172
  ramp_retract: 0.7389873448398308
  retract_rotational: 17.34939359087192
  retract_translational: 394.5120349922388
guidance: true
held_out: 0
max_time_increase: 0.05
n_jobs: 2
n_trials: 280
objectives: effort
operators: 10
out: results/tuned_damping/WH_steady
pruner: median
safety_people: 1000
sampler: tpe
seed: 0
space: damping_steady
storage: null
study_name: drill-schedule-damping-steady-WH
