command: agents.sealed_test
commit: f19a2d30b7f1b8f8fca31ab8f25f48f2c0dd0e8d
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
