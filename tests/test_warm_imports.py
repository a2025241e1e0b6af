"""The test run's bytecode warm-up (``tests/warm_imports.py``) names modules that exist, and none
of the project's: a misspelt name would be skipped in silence, and a module of the project would
compile the tick a second time beside the controller's compile."""

from __future__ import annotations

import importlib.util

from tests.warm_imports import MODULES

PROJECT = ("drill_env", "agents", "tuning", "tests")


def test_every_module_the_warm_up_names_is_installed_by_the_dev_extra() -> None:
    missing = [name for name in MODULES if importlib.util.find_spec(name) is None]
    assert missing == []


def test_the_warm_up_names_none_of_the_project() -> None:
    assert [name for name in MODULES if name.split(".")[0] in PROJECT] == []
