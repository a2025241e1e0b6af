command: agents.select_model
commit: 57e7bbafdea8f3ad3318cd2a27d62e9f5516ec30
env_id: drill_env/CurvedSurfaceDrilling-v2
python: 3.11.7
uncommitted_changes: true
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
