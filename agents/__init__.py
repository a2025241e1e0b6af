"""Policies that set the admittance damping of ``drill_env``, and the commands that make and judge them.

The package is in wings, each a subpackage; a command is a module at the top, named by its verb,
over the wing named by its noun:

| wing | what | commands over it |
|---|---|---|
| ``policies`` | the paper's and tuned schedules, the residual policy, ``load_policy`` | |
| ``training`` | stable-baselines3 runs: config, envs, callbacks, search, resume | ``train``, ``held_out`` |
| ``evaluation`` | episodes on simulated operators, their files, the worker pool | ``evaluate`` |
| ``reporting`` | tables, figures, learning curves, videos | ``curves`` |
| ``optuna_backend`` | Optuna's storage, samplers and pruners, shared with ``tuning`` | |

``bench_train`` (training speed) and ``guard_calibration`` (the stability guard's cases) are
commands over more than one wing.
"""

from agents.policies.loading import GUARDED_PREFIX, POLICY_KINDS, GuardedPolicy, load_policy, split_guarded

__all__ = ["GUARDED_PREFIX", "POLICY_KINDS", "GuardedPolicy", "load_policy", "split_guarded"]
