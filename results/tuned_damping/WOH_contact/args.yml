candidates: 3
enqueue:
- results/tuned_damping/contact_start/air300_h12mm.json
- results/tuned_damping/contact_start/air300_h10mm_t03.json
enqueued:
- free_rotational: 5.0
  free_translational: 100.0
  near_air_rotational: 8.0
  near_air_translational: 300.0
  near_contact_height: 0.012
  near_contact_ramp: 0.0
  near_contact_time: 0.0
  near_radius: 0.1
  near_without_guidance_rotational: 20.0
  near_without_guidance_translational: 1000.0
  ramp_free: 1.0
  ramp_near: 1.0
- free_rotational: 5.0
  free_translational: 100.0
  near_air_rotational: 8.0
  near_air_translational: 300.0
  near_contact_height: 0.01
  near_contact_ramp: 0.0
  near_contact_time: 0.3
  near_radius: 0.1
  near_without_guidance_rotational: 20.0
  near_without_guidance_translational: 1000.0
  ramp_free: 1.0
  ramp_near: 1.0
guidance: false
held_out: 0
max_time_increase: 0.05
n_jobs: 2
n_trials: 220
objectives: effort
operators: 10
out: results/tuned_damping/WOH_contact
pruner: median
safety_people: 300
sampler: tpe
seed: 0
space: approach_contact
storage: null
study_name: drill-schedule-contact-WOH
