"""Import what the tests import from outside the project, so that its bytecode is written once.

The README's test command installs with ``pip install --no-compile``: byte-compiling every
installed file (torch's tens of thousands among them) took pip 89 s of a fresh clone's
install, while the tests import a few thousand of them. Python writes a module's bytecode when
it first imports it, unless ``PYTHONDONTWRITEBYTECODE`` is set (as on some machines); the tests'
``conftest.py`` turns the writing on for the run and starts this script beside the controller's
numba compile, on the core that compile leaves idle, so that the workers and the commands they
start find the bytecode written. A module left out here is written by the first process that
imports it.

``python -m tests.warm_imports`` (no arguments). It never imports the project: the project's
import compiles the tick, which the controller is doing at the same time.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path

# The heavy imports of drill_env, agents, tuning and the tests, and what they pull in.
MODULES = (
    "numpy",
    "numba",
    "scipy.signal",
    "scipy.stats",
    "scipy.integrate",
    "scipy.optimize",
    "scipy.linalg",
    "scipy.ndimage",
    "scipy.sparse",
    "scipy.spatial.transform",
    "statsmodels.stats.proportion",
    "matplotlib.pyplot",
    "mujoco",
    "gymnasium",
    "yaml",
    "tqdm",
    "rich",
    "imageio",
    "filelock",
    "optuna",
    "optuna.storages",
    "optuna.samplers",
    "optuna.pruners",
    "sqlalchemy",
    "psycopg",
    "torch",
    "torch.nn",
    "torch.utils.tensorboard",
    "stable_baselines3",
    "stable_baselines3.common.vec_env",
    "stable_baselines3.common.callbacks",
    "stable_baselines3.common.evaluation",
    "stable_baselines3.common.monitor",
    "stable_baselines3.common.logger",
    "rl_zoo3",
)


def written() -> bool:
    """True if torch's bytecode is there already (pip compiled it, or an earlier run wrote it)."""
    spec = importlib.util.find_spec("torch")
    if spec is None or spec.origin is None:
        return True  # not installed: nothing to warm; the tests that need it say so
    return Path(importlib.util.cache_from_source(spec.origin)).exists()


def main() -> None:
    sys.dont_write_bytecode = False
    for name in MODULES:
        try:
            importlib.import_module(name)
        except ImportError:
            pass  # an optional extra not installed; the tests that need it skip or say so


if __name__ == "__main__":
    main()
