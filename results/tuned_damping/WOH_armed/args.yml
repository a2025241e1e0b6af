candidates: 3
enqueue:
- results/tuned_damping/WOH_contact/candidates/trial0237.json
enqueued:
- free_rotational: 16.96615676129982
  free_translational: 74.18290603106199
  near_air_rotational: 42.56020942397771
  near_air_translational: 573.602714900342
  near_contact_height: 0.006888675792005323
  near_contact_ramp: 0.2
  near_contact_time: 0.3
  near_radius: 0.11550158385019295
  near_without_guidance_rotational: 5.906272070022053
  near_without_guidance_translational: 1050.4885585371567
  ramp_free: 0.5850282716676717
  ramp_near: 1.242564019947286
guidance: false
held_out: 0
max_time_increase: 0.05
n_jobs: 2
n_trials: 200
objectives: effort
operators: 10
out: results/tuned_damping/WOH_armed
pruner: median
safety_people: 300
sampler: tpe
seed: 0
space: approach_armed
storage: null
study_name: drill-schedule-armed-WOH
