candidates: 3
enqueue:
- results/tuned_mass/WOH/best_schedule.json
enqueued:
- free_rotational: 3.2826257991363805
  free_translational: 73.60917332522659
  near_radius: 0.1147830243911968
  near_without_guidance_rotational: 33.07135953629864
  near_without_guidance_translational: 636.3526468418291
  ramp_free: 0.4297330843563135
  ramp_near: 1.146130006615428
guidance: false
held_out: 0
max_time_increase: 0.05
n_jobs: 1
n_trials: 30
objectives: effort
operators: 10
out: results/tuned_damping/WOH_from_mass
pruner: median
safety_people: 300
sampler: tpe
seed: 0
space: approach
storage: null
study_name: drill-schedule-approach-WOH-from-mass
