"""Behaviour is unchanged: 4 sessions and 3 env episodes give the numbers recorded in
``tests/data/fingerprint.npz`` (``tests/fingerprint.py`` says how they were made)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.fingerprint import STORED, differences, fingerprint


@pytest.mark.slow
def test_fingerprint_matches_the_recorded_runs() -> None:
    with np.load(STORED) as stored_file:
        stored = dict(stored_file)
    now = fingerprint()
    endings = {key: value for key, value in stored.items() if key.endswith("termination")}
    assert {key: now[key].tobytes() for key in endings} == {
        key: value.tobytes() for key, value in endings.items()
    }
    lines = differences(stored, now, rtol=1e-9)
    assert not lines, "\n".join(lines[:20])
