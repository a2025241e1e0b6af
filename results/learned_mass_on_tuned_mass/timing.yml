- from_step: 0
  steps: 401408
  seconds: 2255.0
  steps_per_second: 178.0
