- from_step: 0
  steps: 401408
  seconds: 875.5
  steps_per_second: 458.5
