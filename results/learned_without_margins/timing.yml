- from_step: 220000
  steps: 581632
  seconds: 3893.9
  steps_per_second: 149.4
