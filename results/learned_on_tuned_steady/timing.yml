- from_step: 0
  steps: 401408
  seconds: 1740.1
  steps_per_second: 230.7
