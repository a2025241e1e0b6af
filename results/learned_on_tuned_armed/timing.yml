- from_step: 0
  steps: 401408
  seconds: 1088.1
  steps_per_second: 368.9
