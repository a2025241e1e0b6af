"""The README's code runs as a newcomer would paste it: each ``python`` block, in a fresh namespace."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
BLOCKS = re.findall(r"```python\n(.*?)```", README, flags=re.DOTALL)


def test_the_readme_has_code_to_run() -> None:
    assert len(BLOCKS) >= 2
    assert (
        README.split("```")[1].startswith("bash\npython3 -m venv .venv")
        and "agents.evaluate" in README.split("```")[1]
    )
    assert "pytest" in README.split("```")[3], "the second code block is the test command"


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs(index: int, capsys: pytest.CaptureFixture[str]) -> None:
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), {"__name__": "readme"})
    printed = capsys.readouterr().out.split()
    assert printed, "every block prints what it shows"


def test_the_readme_cell_example_moves_at_force_over_damping() -> None:
    """What the README's cell example prints: 20 N on b = 100 N s/m with the paper's 50 kg
    virtual mass, 2 s in, is F/b (1 - exp(-t b/m)) = 0.196 m/s along -x (first-order response)."""
    block = next(b for b in BLOCKS if "ScriptedWrench" in b)
    namespace: dict = {"__name__": "readme", "print": lambda *args: None}
    exec(compile(block, "README.md cell block", "exec"), namespace)
    speed = namespace["cell"].tip_twist[:3]
    assert speed[0] == pytest.approx(-0.2 * (1 - 2.718281828**-4), rel=0.02)
    assert abs(speed[1]) < 0.002 and abs(speed[2]) < 0.002
