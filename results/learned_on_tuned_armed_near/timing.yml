- from_step: 0
  steps: 401408
  seconds: 914.7
  steps_per_second: 438.9
