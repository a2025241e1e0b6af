- from_step: 267462
  steps: 534528
  seconds: 3408.1
  steps_per_second: 156.8
