command: agents.evaluate
commit: 9f4351d5f8616faae2a31e8144c1b04c2fd8f4d5
python: 3.11.7
uncommitted_changes: false
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
