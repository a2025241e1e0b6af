candidates: 4
enqueue:
- results/tuned_damping/WH_steady/best_schedule.json
enqueued:
- align_rotational: 57.94927587095518
  align_translational: 2193.419414010431
  drill_rotational: 93.50459542817653
  drill_translational: 616.8602817355127
  free_rotational: 15.24073456983355
  free_translational: 30.063928513279308
  near_radius: 0.1874138882317794
  near_rotational: 44.60678460184809
  near_translational: 412.59646072688946
  ramp_align: 0.09524606322232829
  ramp_drill: 0.9707201646826319
  ramp_free: 0.18773423290524635
  ramp_near: 0.3
  ramp_retract: 0.3086002698791372
  retract_rotational: 77.77099742552149
  retract_translational: 41.3176533953453
guidance: true
held_out: 0
max_time_increase: 0.05
n_jobs: 2
n_trials: 300
objectives: effort
operators: 10
out: results/tuned_damping/WH_steady_armed
pruner: median
safety_people: 1000
sampler: tpe
seed: 0
space: damping_steady_armed
storage: null
study_name: drill-schedule-damping-steady-armed-WH
