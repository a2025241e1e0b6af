command: agents.train
commit: ae457eb91272e2b0154222c4eb3c27fa983c7fd9
env_id: drill_env/CurvedSurfaceDrilling-v2
python: 3.11.7
uncommitted_changes: false
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
