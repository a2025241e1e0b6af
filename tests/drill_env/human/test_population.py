"""The population of simulated people against PARAMETERS.md 7.2 (and 3.1-3.4 where 7.2 refers to
them): every draw within the published ranges, the ranges spanned, the stiffness log-uniform, the
same seed the same person, and the held-out people apart from the training ones."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pytest

from drill_env.human import (
    HELD_OUT_SEED_START,
    VALIDATION_SEED_START,
    HumanOperator,
    OperatorParameters,
    sample_operator,
    sample_parameters,
)

# The documented ranges, copied from PARAMETERS.md (not from the code).
DOCUMENTED = {
    "hand_mass": (0.8, 3.0),  # 7.2 M_h
    "stiffness": (150.0, 1500.0),  # 7.2 K_h, log
    "force_slope": (5.0, 40.0),  # 7.2 c_F
    "damping_ratio": (0.2, 0.5),  # 7.2 zeta_h
    "rotational_stiffness": (2.0, 30.0),  # 7.2 K_rot,h
    "rotational_damping": (0.05, 0.5),  # 7.2 B_rot,h
    "anisotropy": (1.5, 4.0),  # 7.2 anisotropy
    "anisotropy_angle": (-np.deg2rad(30.0), np.deg2rad(30.0)),  # 7.2 random orientation +-30 deg
    "reaction_delay": (0.12, 0.25),  # 7.2 voluntary reaction delay
    "movement_time": (0.8, 3.0),  # 7.2 movement duration per segment
    "force_cap": (25.0, 60.0),  # 7.2 free-space guiding force cap
    "torque_cap": (4.0, 12.0),  # 7.2 wrist torque caps
    "drilling_push": (10.0, 80.0),  # 7.2 drilling push, robot-assisted
    "tremor_frequency": (6.0, 12.0),  # 7.2 tremor centre
    "tremor_amplitude": (0.05, 0.5),  # 7.2 tremor force
    "cocontraction": (0.2, 1.0),  # 7.2 co-contraction on contact
    "cocontraction_stiffness": (1000.0, 2500.0),  # 3.1 c_cc
    "lateral_push_fraction": (0.0, 0.15),  # 3.4: professionals push ~13 % sideways
}
PEOPLE = [sample_parameters(seed) for seed in range(400)]


@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_every_person_lies_within_the_published_range(name: str) -> None:
    low, high = DOCUMENTED[name]
    values = np.array([getattr(person, name) for person in PEOPLE])
    assert values.min() >= low and values.max() <= high


@pytest.mark.parametrize("name", ["hand_mass", "reaction_delay", "movement_time", "tremor_frequency"])
def test_the_population_spans_the_published_range(name: str) -> None:
    low, high = DOCUMENTED[name]
    values = np.array([getattr(person, name) for person in PEOPLE])
    assert values.min() < low + 0.02 * (high - low) and values.max() > high - 0.02 * (high - low)


def test_the_arm_stiffness_is_log_uniform() -> None:
    """Half the people lie below the geometric mean of the range (a uniform draw puts a quarter there)."""
    low, high = DOCUMENTED["stiffness"]
    stiffness = np.array([sample_parameters(seed).stiffness for seed in range(2000)])
    assert np.mean(stiffness < np.sqrt(low * high)) == pytest.approx(0.5, abs=0.04)


def test_the_same_seed_is_the_same_person_and_another_seed_another() -> None:
    assert sample_parameters(7) == sample_parameters(7)
    assert sample_parameters(7) != sample_parameters(8)
    assert sample_operator(7).params == sample_parameters(7)
    assert isinstance(sample_operator(7), HumanOperator)


def test_the_held_out_and_validation_people_are_not_among_the_training_people() -> None:
    assert HELD_OUT_SEED_START == 1_000_000  # as README.md and docs/model.md say
    assert VALIDATION_SEED_START == 900_000  # as docs/learning.md says
    training = {sample_parameters(seed) for seed in range(300)}
    validation = {sample_parameters(VALIDATION_SEED_START + seed) for seed in range(300)}
    held_out = {sample_parameters(HELD_OUT_SEED_START + seed) for seed in range(300)}
    assert len(training) == len(validation) == len(held_out) == 300
    assert training.isdisjoint(held_out) and training.isdisjoint(validation)
    assert validation.isdisjoint(held_out)


def test_a_person_outside_the_physical_range_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="hand_mass"):
        OperatorParameters(hand_mass=50.0)
    with pytest.raises(ValueError, match="tremor_frequency"):
        OperatorParameters(tremor_frequency=float("nan"))
    with pytest.raises(ValueError, match="seed"):
        sample_operator(-1)
    with pytest.raises(TypeError, match="seed"):
        sample_operator(True)


def test_the_adaptive_person_is_the_same_draw_but_for_the_alignment_by_eye() -> None:
    """docs/human.md: the adaptive person's population is the fixed-pace person's but for three
    ranges calibrated to the paper's Experiment I (copied here from the doc, not the code), drawn
    from the same numbers, so that a seed is the same person in both but for these."""
    calibrated = {
        "perception_noise": (np.deg2rad(1.0), np.deg2rad(5.0)),
        "alignment_tolerance": (np.deg2rad(4.0), np.deg2rad(14.0)),
        "display_reading_time": (1.0, 3.0),
    }
    fixed = [sample_parameters(seed, "fixed") for seed in range(300)]
    adaptive = [sample_parameters(seed, "adaptive") for seed in range(300)]
    for before, after in zip(fixed, adaptive, strict=True):
        changed = {f for f in calibrated if getattr(before, f) != getattr(after, f)}
        assert changed == set(calibrated)
        assert before == OperatorParameters(**{**asdict(after), **{f: getattr(before, f) for f in changed}})
    for name, (low, high) in calibrated.items():
        values = np.array([getattr(person, name) for person in adaptive])
        assert values.min() >= low and values.max() <= high
        assert values.min() < low + 0.05 * (high - low) and values.max() > high - 0.05 * (high - low)
    # Linear draws of one uniform number: the ranks of the two persons' tolerances agree.
    ranks = [np.argsort([p.alignment_tolerance for p in people]) for people in (fixed, adaptive)]
    assert np.array_equal(*ranks)


def test_an_unknown_operator_model_is_refused_by_name() -> None:
    from drill_env.errors import BadValueError

    with pytest.raises(BadValueError, match=r"operator model.*'tired'"):
        sample_parameters(3, "tired")
    with pytest.raises(BadValueError, match=r"operator model.*'tired'"):
        sample_operator(3, "tired")
