- from_step: 0
  steps: 100352
  seconds: 1980.4
  steps_per_second: 50.7
