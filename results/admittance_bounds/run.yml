command: drill_env.admittance_bounds
commit: 7798b94f4b29dd0846bac0775ce493fe38f3f695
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
