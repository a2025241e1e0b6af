"""The hand command's compiled packing against its field-by-field path, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.errors import BadValueError
from drill_env.sim.hand import COMMAND_SIZE, HandCommand


def _random_command(rng: np.random.Generator) -> HandCommand:
    def spd() -> np.ndarray:
        a = rng.normal(size=(3, 3))
        return a @ a.T

    return HandCommand(
        grasp=bool(rng.integers(2)),
        position=rng.normal(size=3),
        velocity=rng.normal(size=3),
        orientation=np.linalg.qr(rng.normal(size=(3, 3)))[0],
        angular_velocity=rng.normal(size=3),
        stiffness=spd(),
        damping=spd(),
        rotational_stiffness=float(rng.uniform(0, 5)),
        rotational_damping=float(rng.uniform(0, 1)),
        mass=float(rng.uniform(0, 3)),
        force_slope=float(rng.uniform(0, 20)),
        force_cap=float(rng.choice([np.inf, 60.0])),
        torque_cap=float(rng.uniform(1, 5)),
        feedforward=rng.normal(size=6),
        start_time=float(rng.uniform(0, 60)),
        tremor=rng.normal(size=(20, 3)),
        cocontraction=float(rng.uniform(0, 1)),
    )


def test_the_compiled_packing_writes_what_the_field_by_field_path_writes() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        command = _random_command(rng)
        fast, checked = np.full(COMMAND_SIZE, np.nan), np.full(COMMAND_SIZE, np.nan)
        command.pack(fast)
        command._pack_checked(checked)
        np.testing.assert_array_equal(fast, checked)
        tremor = np.empty((20, 3))
        command.pack_tremor(tremor)
        np.testing.assert_array_equal(tremor, command.tremor)
    cut = np.empty((7, 3))
    command.pack_tremor(cut)  # another length: cycled or cut, as np.resize
    np.testing.assert_array_equal(cut, command.tremor[:7])


def test_a_non_finite_field_is_still_refused_by_name() -> None:
    command = _random_command(np.random.default_rng(4))
    command.velocity[1] = np.nan  # after construction: pack is where it is caught
    with pytest.raises(BadValueError, match="velocity must be finite"):
        command.pack(np.empty(COMMAND_SIZE))
    command = _random_command(np.random.default_rng(5))
    command.tremor[3, 2] = np.inf
    with pytest.raises(BadValueError, match="tremor must be a finite"):
        command.pack_tremor(np.empty((20, 3)))
