command: agents.evaluate
commit: 1d367ab06b480091ae7ac7929554d94cbb1b88a2
env_id: drill_env/CurvedSurfaceDrilling-v1
python: 3.11.7
uncommitted_changes: true
versions:
  drill_env: 0.1.0
  gymnasium: 1.4.0
  mujoco: 4.0.0
  numba: 0.68.1
  numpy: 2.4.6
  scipy: 1.17.1
