- from_step: 0
  steps: 401408
  seconds: 2618.0
  steps_per_second: 153.3
