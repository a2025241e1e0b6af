command: agents.evaluate
commit: a184d2606461a1e9f5e9ce20b2240e8cbe66fabf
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
