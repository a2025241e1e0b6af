command: agents.safety_check
commit: d5fa1b72f31842d4c727c53fb1bb3f6cd85f5204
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
