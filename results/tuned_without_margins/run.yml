command: tuning.study
commit: d2aae513ffb6545611ccf31f64055f637d3c050b
python: 3.11.7
uncommitted_changes: false
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
