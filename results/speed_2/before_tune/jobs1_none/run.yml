command: tuning.study
commit: a87facd62771fa0496af04a00849f20bb5a65e30
python: 3.11.7
uncommitted_changes: false
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
