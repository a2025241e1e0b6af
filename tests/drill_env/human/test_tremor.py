"""Tremor against its documented spectrum and size: a peak in the physiological 6-12 Hz band
(Lakie et al. 2015), a band about 4 Hz wide round the person's tremor frequency, 0.05-0.5 N RMS at
the handle, default 9 Hz and 0.2 N (PARAMETERS.md 3.3 and 7.2)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from drill_env.human import HumanOperator, OperatorParameters
from drill_env.human.tremor import TREMOR_RATE, TREMOR_SECONDS, Tremor, draw_tremor
from tests.held_tool import HeldTool


def spectrum(force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Welch power spectral density, averaged over the three axes."""
    frequency, power = signal.welch(force, fs=TREMOR_RATE, nperseg=2048, axis=0)
    return frequency, power.mean(axis=1)


def band_share(frequency: np.ndarray, power: np.ndarray, low: float, high: float) -> float:
    inside = (frequency >= low) & (frequency <= high)
    return float(power[inside].sum() / power.sum())


@pytest.mark.parametrize("centre", [6.0, 9.0, 12.0])
def test_the_tremor_band_is_about_4_hz_wide_around_the_tremor_frequency(centre: float) -> None:
    force = draw_tremor(np.random.default_rng(3), centre, 0.2)
    frequency, power = spectrum(force)
    half_power = frequency[power >= power.max() / 2.0]
    assert (half_power.min() + half_power.max()) / 2.0 == pytest.approx(centre, abs=0.5)
    assert 2.5 <= half_power.max() - half_power.min() <= 4.5
    assert band_share(frequency, power, centre - 2.0, centre + 2.0) > 0.7
    # Apart from what a person does on purpose: voluntary force lies mostly below 2-3 Hz
    # (PARAMETERS.md 5.3).
    assert band_share(frequency, power, 0.0, 2.0) < 0.005


@pytest.mark.parametrize("amplitude", [0.05, 0.2, 0.5])
def test_the_tremor_force_has_the_persons_rms_on_each_axis(amplitude: float) -> None:
    force = draw_tremor(np.random.default_rng(5), 9.0, amplitude)
    assert force.shape == (int(TREMOR_SECONDS * TREMOR_RATE), 3)
    np.testing.assert_allclose(np.sqrt(np.mean(force**2, axis=0)), amplitude, rtol=1e-4)


def test_the_three_axes_tremble_independently() -> None:
    force = draw_tremor(np.random.default_rng(6), 9.0, 0.2)
    correlation = np.corrcoef(force.T)
    assert np.abs(correlation[np.triu_indices(3, 1)]).max() < 0.15


def test_the_tremor_is_handed_out_tick_by_tick_and_repeats() -> None:
    samples = np.arange(30.0).reshape(10, 3)
    tremor = Tremor(samples)
    pieces = [tremor.take(4) for _ in range(5)]
    np.testing.assert_array_equal(np.concatenate(pieces), samples[np.arange(20) % 10])


def test_no_tremor_draws_no_random_numbers() -> None:
    rng = np.random.default_rng(8)
    tremor = Tremor.draw(rng, 9.0, 0.0)
    np.testing.assert_array_equal(tremor.take(5), np.zeros((5, 3)))
    assert rng.random() == np.random.default_rng(8).random()


def test_the_default_operators_hand_trembles_at_02_n_round_9_hz() -> None:
    operator = HumanOperator(OperatorParameters())
    operator.reset(np.random.default_rng(2))
    tool = HeldTool(decision_ticks=20)
    commands = []
    for k in range(1000):  # 20 s of decisions, 20 ticks each
        tool.time = k * 0.02
        commands.append(operator.act(tool, None).tremor)
    force = np.concatenate(commands)
    assert force.shape == (20_000, 3)
    assert np.sqrt(np.mean(force**2)) == pytest.approx(0.2, rel=0.1)
    frequency, power = spectrum(force)
    assert band_share(frequency, power, 6.0, 12.0) > 0.8
