- from_step: 0
  steps: 100352
  seconds: 2061.6
  steps_per_second: 48.7
