- from_step: 0
  steps: 401408
  seconds: 1277.2
  steps_per_second: 314.3
