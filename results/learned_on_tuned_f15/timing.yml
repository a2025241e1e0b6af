- from_step: 0
  steps: 280576
  seconds: 3036.7
  steps_per_second: 92.4
