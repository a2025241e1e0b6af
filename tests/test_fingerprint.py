"""Behaviour is unchanged: 5 sessions and 4 env episodes give the numbers recorded in
``tests/data/fingerprint.npz`` (``tests/fingerprint.py`` says how they were made), each run in a
test of its own so that they run in parallel; together they check every stored number."""

from __future__ import annotations

import numpy as np
import pytest

from tests.fingerprint import RUNS, STORED, differences, run_fingerprint


def _stored() -> dict[str, np.ndarray]:
    with np.load(STORED) as stored_file:
        return dict(stored_file)


def test_every_stored_number_belongs_to_a_run_the_tests_play() -> None:
    """The runs' tests below check the stored keys of their run: that they are all of them."""
    assert {key.split("/")[0] for key in _stored()} == set(RUNS)


@pytest.mark.slow
@pytest.mark.parametrize("name", RUNS)
def test_fingerprint_matches_the_recorded_runs(name: str) -> None:
    stored = {key: value for key, value in _stored().items() if key.split("/")[0] == name}
    now = run_fingerprint(name)
    endings = {key: value for key, value in stored.items() if key.endswith("termination")}
    assert {key: now[key].tobytes() for key in endings} == {
        key: value.tobytes() for key, value in endings.items()
    }
    lines = differences(stored, now, rtol=1e-9)
    assert not lines, "\n".join(lines[:20])
