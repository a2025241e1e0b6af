"""The commands stay reachable both ways: as the console scripts of ``[project.scripts]``
and as the ``python -m <package>.<name>`` that the results' ``command.txt`` files name (a result
must stay reproducible by the command it records)."""

from __future__ import annotations

import importlib
import importlib.util
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
DRILL_ENV_SCRIPTS = {name: target for name, target in SCRIPTS.items() if target.startswith("drill_env.")}
RECORDED = sorted(
    {
        module
        for path in (ROOT / "results").rglob("*command.txt")
        for module in re.findall(r"python -m ((?:drill_env|agents|tuning)[\w.]*)", path.read_text())
    }
)


def test_every_command_has_a_console_script() -> None:
    for module in ("experiment1", "bench", "demo", "stability_map", "oscillation_calibration", "guard_demo"):
        assert f"drill_env.{module}:main" in DRILL_ENV_SCRIPTS.values(), module


@pytest.mark.parametrize("name", sorted(DRILL_ENV_SCRIPTS))
def test_drill_env_scripts_are_named_by_their_module(name: str) -> None:
    module_name = DRILL_ENV_SCRIPTS[name].split(":")[0]
    assert name == "drill-env-" + module_name.removeprefix("drill_env.").replace("_", "-") or (
        name == "drill-env-render" and module_name == "drill_env.rendering"
    )


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_console_script_names_a_main(name: str) -> None:
    assert name.startswith("drill-env-"), "every script shares the prefix, so that a shell lists them"
    module_name, function = SCRIPTS[name].split(":")
    assert callable(getattr(importlib.import_module(module_name), function))


def test_every_command_module_has_a_console_script() -> None:
    commands = {
        "agents.evaluate",
        "agents.train",
        "agents.held_out",
        "agents.curves",
        "agents.bench_train",
        "agents.guard_calibration",
        "tuning.study",
        "tuning.report",
        "tuning.bench",
        "tuning.combine",
        "agents.safety_check",
        "agents.sealed_test",
        "agents.select_model",
    }
    assert commands <= {target.split(":")[0] for target in SCRIPTS.values()}


@pytest.mark.parametrize("module", RECORDED)
def test_recorded_python_m_command_still_runs(module: str) -> None:
    spec = importlib.util.find_spec(module)
    assert spec is not None and spec.origin is not None, f"{module} is gone"
    assert spec.submodule_search_locations is None, f"{module} is a package, not a command module"
    assert 'if __name__ == "__main__":' in Path(spec.origin).read_text()


def test_the_results_name_python_m_commands() -> None:
    assert {
        "drill_env.experiment1",
        "drill_env.stability_map",
        "drill_env.oscillation_calibration",
        "agents.evaluate",
        "agents.train",
        "agents.curves",
        "tuning.study",
    } <= set(RECORDED)
