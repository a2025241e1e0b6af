- from_step: 0
  steps: 401408
  seconds: 1168.9
  steps_per_second: 343.4
