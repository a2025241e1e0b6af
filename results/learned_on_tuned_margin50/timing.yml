- from_step: 0
  steps: 401408
  seconds: 1655.6
  steps_per_second: 242.5
