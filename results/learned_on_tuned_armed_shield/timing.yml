- from_step: 0
  steps: 401408
  seconds: 2149.9
  steps_per_second: 186.7
