"""Who a simulated person is: their parameters, what a person can physically be, and the
population they are drawn from (PARAMETERS.md 7.2); the same seed is the same person.

Seeds below :data:`VALIDATION_SEED_START` are the training people (tuning and learning draw
here); from it up to :data:`TEST_SEED_START` the validation people: a learner's checks while it
trains (below :data:`HELD_OUT_SEED_START`), and from 1 000 000, the range that reports, the
calibrations and development have looked at, the people of every development figure, model
selection and the safety check. From :data:`TEST_SEED_START` on lies the sealed test population,
in blocks of :data:`TEST_BLOCK_SIZE`: a person there is drawn only while the final evaluation
command (``agents.sealed_test``) has opened that block (:func:`open_test_block`), and every run of that
command is written to its ledger.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields

import numpy as np

from drill_env.errors import BadValueError, SealedPopulationError


@dataclass(frozen=True)
class OperatorParameters:
    """One person. Defaults: PARAMETERS.md 7.2's; ranges in :data:`POPULATION`."""

    hand_mass: float = 1.5
    """Hand and arm mass felt at the handle, M_h [kg]."""
    stiffness: float = 500.0
    """Translational arm stiffness when guiding, K_h [N/m] (geometric mean of the ellipse)."""
    anisotropy: float = 2.0
    """Major/minor axis ratio of the stiffness ellipse in the horizontal plane."""
    anisotropy_angle: float = 0.0
    """Direction of the major axis from world x [rad]."""
    force_slope: float = 20.0
    """Stiffening with force, c_F [(N/m)/N]."""
    damping_ratio: float = 0.3
    """zeta_h: arm damping B_h = 2 zeta_h sqrt(K_h M_h), kept as K_h changes."""
    rotational_stiffness: float = 10.0
    """Wrist stiffness on the handle [N m/rad]."""
    rotational_damping: float = 0.2
    """Wrist damping [N m s/rad]."""
    cocontraction: float = 0.6
    """Co-contraction while pushing the drill, u_cc in [0, 1]."""
    cocontraction_stiffness: float = 1500.0
    """Stiffness added at full co-contraction, c_cc [N/m]; the wrist's scales by (1 + 2 u_cc)."""
    cocontraction_rise: float = 0.3
    """Time for the co-contraction to build once pushing [s]."""
    reaction_delay: float = 0.18
    """Voluntary reaction / visual feedback delay [s]."""
    movement_time: float = 1.5
    """Duration of a 0.2 m minimum-jerk sub-movement [s] (longer ones take longer, as sqrt)."""
    endpoint_noise: float = 0.005
    """Standard deviation of where a sub-movement ends [m]."""
    orientation_noise: float = np.deg2rad(2.0)
    """Standard deviation of the orientation a sub-movement ends at [rad]."""
    force_cap: float = 40.0
    """Largest force the hand applies [N] (raised to ``drilling_push`` if that is larger)."""
    torque_cap: float = 7.0
    """Largest wrist torque [N m] (extension-limited)."""
    drilling_push: float = 30.0
    """Feed-forward push when drilling [N]."""
    push_ramp: float = 0.5
    """Time to build the push [s]."""
    lateral_push_fraction: float = 0.0
    """Sideways force while drilling, as a fraction of the push (professionals ~0.13)."""
    tremor_frequency: float = 9.0
    """Centre of the physiological tremor band [Hz]."""
    tremor_amplitude: float = 0.2
    """RMS tremor force per axis [N]."""
    rough_alignment_error: float = np.deg2rad(5.0)
    """How far off the drilling axis a rough alignment ends, on average [rad] (WH)."""
    perception_noise: float = np.deg2rad(1.5)
    """Standard deviation of the angle errors as read from the display [rad] (WOH)."""
    alignment_tolerance: float = np.deg2rad(3.0)
    """The person stops correcting when the displayed errors look smaller than this [rad]."""
    correction_gain: float = 0.8
    """Fraction of a perceived error a corrective sub-movement removes."""
    precision_cocontraction: float = 0.3
    """Co-contraction while aligning and aiming by hand, u_cc in [0, 1]: people stiffen the arm
    for accuracy (Gribble et al. 2003, J Neurophysiol)."""
    effort_weight: float = 1.0
    """How much a joule of metabolic energy counts, against time, in the self-paced person's
    choice of duration (``drill_env.human.pace``): about objectively (1) on average, with a wide
    spread between people (Summerside & Ahmed 2021)."""
    time_cost: float = 25.0
    """What a second of a movement costs the self-paced person [W] (25 W: Wong, Cluff & Kuo 2021,
    fitted to reach durations; Shadmehr et al. 2016)."""
    load_memory: float = 4.0
    """Time constant of the self-paced person's memory of the load they felt, in seconds of moving
    (``drill_env.human.load``) [U]."""
    adaptation_gain: float = 0.4
    """How fast co-contraction rises along a felt instability [1/s per threshold's worth]
    (``drill_env.human.adaptation``) [U]."""
    adaptation_relaxation: float = 6.0
    """Time constant of its decay while the tool stays stable [s] [U]."""
    display_reading_time: float = 1.0
    """Without guidance, how long the self-paced person takes to read the display's two error
    bars before each turn by eye, the tool at rest [s] ([calibrated]: to the paper's Experiment I
    time saving with guidance, on validation people; docs/human.md)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            low, high = PHYSICAL_RANGES[f.name]
            if not np.isfinite(value) or not low <= value <= high:
                raise BadValueError(
                    f"operator {f.name} = {value!r} is outside its physical range [{low}, {high}]"
                )


# What a person can physically be (wider than the population); outside: ValueError.
PHYSICAL_RANGES: dict[str, tuple[float, float]] = {
    "hand_mass": (0.1, 10.0),
    "stiffness": (10.0, 10_000.0),
    "anisotropy": (1.0, 10.0),
    "anisotropy_angle": (-np.pi, np.pi),
    "force_slope": (0.0, 100.0),
    "damping_ratio": (0.01, 2.0),
    "rotational_stiffness": (0.1, 100.0),
    "rotational_damping": (0.0, 5.0),
    "cocontraction": (0.0, 1.0),
    "cocontraction_stiffness": (0.0, 5000.0),
    "cocontraction_rise": (0.01, 2.0),
    "reaction_delay": (0.05, 0.5),
    "movement_time": (0.2, 5.0),
    "endpoint_noise": (0.0, 0.05),
    "orientation_noise": (0.0, np.deg2rad(20.0)),
    "force_cap": (5.0, 300.0),
    "torque_cap": (0.5, 30.0),
    "drilling_push": (0.0, 300.0),
    "push_ramp": (0.01, 5.0),
    "lateral_push_fraction": (0.0, 1.0),
    "tremor_frequency": (3.0, 15.0),
    "tremor_amplitude": (0.0, 2.0),
    "rough_alignment_error": (0.0, np.deg2rad(30.0)),
    "perception_noise": (0.0, np.deg2rad(10.0)),
    "alignment_tolerance": (np.deg2rad(0.2), np.deg2rad(20.0)),
    "correction_gain": (0.1, 1.5),
    "precision_cocontraction": (0.0, 1.0),
    "effort_weight": (0.05, 20.0),
    "time_cost": (0.0, 500.0),
    "load_memory": (0.1, 100.0),
    "adaptation_gain": (0.0, 100.0),
    "adaptation_relaxation": (0.1, 600.0),
    "display_reading_time": (0.0, 10.0),
}

# The population a simulated operator is drawn from (PARAMETERS.md 7.2; [U] unless noted there):
# name -> (low, high, scale), scale "log" draws log-uniformly.
POPULATION: dict[str, tuple[float, float, str]] = {
    "hand_mass": (0.8, 3.0, "linear"),
    "stiffness": (150.0, 1500.0, "log"),
    "anisotropy": (1.5, 4.0, "linear"),
    "anisotropy_angle": (-np.deg2rad(30.0), np.deg2rad(30.0), "linear"),
    "force_slope": (5.0, 40.0, "linear"),
    "damping_ratio": (0.2, 0.5, "linear"),
    "rotational_stiffness": (2.0, 30.0, "log"),
    "rotational_damping": (0.05, 0.5, "log"),
    "cocontraction": (0.2, 1.0, "linear"),
    "cocontraction_stiffness": (1000.0, 2500.0, "linear"),
    "reaction_delay": (0.12, 0.25, "linear"),
    "movement_time": (0.8, 3.0, "linear"),
    "force_cap": (25.0, 60.0, "linear"),
    "torque_cap": (4.0, 12.0, "linear"),
    "drilling_push": (20.0, 60.0, "linear"),
    "lateral_push_fraction": (0.0, 0.15, "linear"),
    "tremor_frequency": (6.0, 12.0, "linear"),
    "tremor_amplitude": (0.05, 0.5, "log"),
    "rough_alignment_error": (np.deg2rad(3.0), np.deg2rad(10.0), "linear"),
    "perception_noise": (np.deg2rad(0.5), np.deg2rad(3.0), "linear"),
    "alignment_tolerance": (np.deg2rad(1.5), np.deg2rad(6.0), "linear"),
    "correction_gain": (0.6, 1.0, "linear"),
    "precision_cocontraction": (0.1, 0.5, "linear"),
    # The self-paced person's (``operator_model="adaptive"``); drawn after the others, so that a
    # seed gives the same values of these as before they were added.
    "effort_weight": (0.5, 2.0, "log"),
    "time_cost": (12.5, 50.0, "log"),
    "load_memory": (2.0, 8.0, "log"),
    "adaptation_gain": (0.2, 0.8, "log"),
    "adaptation_relaxation": (3.0, 10.0, "log"),
    "display_reading_time": (0.5, 2.0, "log"),
}


VALIDATION_SEED_START = 900_000
"""Population seeds from here to :data:`HELD_OUT_SEED_START` are kept for validation while
learning (choosing the best model, pruning a hyperparameter search); tuning and learning train on
operators below it, so that the people who pick the best model are not the ones it learnt from."""
HELD_OUT_SEED_START = 1_000_000
"""Population seeds from here (up to :data:`TEST_SEED_START`) are the validation people of
evaluations (Experiment I, comparisons of schedules, the safety check); tuning and learning never
draw operators from it. They have served development, so they are validation, not a test."""
TEST_SEED_START = 10_000_000
"""The sealed test population starts here: drawn only inside :func:`open_test_block`."""
TEST_BLOCK_SIZE = 100_000
"""Seeds of one test block; a report made after a change that followed a look takes the next."""
TEST_BLOCK_VARIABLE = "DRILL_ENV_OPEN_TEST_BLOCK"
"""The environment variable that holds the open block (inherited by worker processes)."""


def sealed_block_seeds(block: int) -> tuple[int, int]:
    """The seeds ``[low, high)`` of test block ``block``."""
    if not isinstance(block, int) or isinstance(block, bool) or block < 0:
        raise BadValueError(f"a test block is a non-negative int, got {block!r}")
    low = TEST_SEED_START + block * TEST_BLOCK_SIZE
    return low, low + TEST_BLOCK_SIZE


@contextmanager
def open_test_block(block: int) -> Iterator[tuple[int, int]]:
    """Let this process and the workers it starts draw the people of test block ``block``; for
    the final evaluation command only."""
    seeds = sealed_block_seeds(block)
    before = os.environ.get(TEST_BLOCK_VARIABLE)
    os.environ[TEST_BLOCK_VARIABLE] = str(block)
    try:
        yield seeds
    finally:
        if before is None:
            os.environ.pop(TEST_BLOCK_VARIABLE, None)
        else:
            os.environ[TEST_BLOCK_VARIABLE] = before


def check_unsealed(seed: int) -> None:
    """Refuse a person of the sealed test population unless their block is open."""
    if seed < TEST_SEED_START:
        return
    block = (seed - TEST_SEED_START) // TEST_BLOCK_SIZE
    if os.environ.get(TEST_BLOCK_VARIABLE) != str(block):
        raise SealedPopulationError(
            f"operator seed {seed} is in the sealed test population (block {block}, seeds from "
            f"{TEST_SEED_START}): only the final evaluation, python -m agents.sealed_test, draws it; "
            f"develop, select and calibrate on seeds below {TEST_SEED_START}"
        )


ADAPTIVE_POPULATION: dict[str, tuple[float, float, str]] = {
    **POPULATION,
    # How the adaptive person aligns by eye, calibrated on validation people (900 400-900 449,
    # docs/human.md) to the paper's Experiment I without guidance: errors at drill start of 3-16
    # degrees, guidance saving 26 % of the time and 16 % of the effort. With the fixed-pace
    # person's ranges above the adaptive person's polar error stayed under the paper's 3 degrees,
    # and it aligned faster than the paper's participants did.
    "perception_noise": (np.deg2rad(1.0), np.deg2rad(5.0), "linear"),
    "alignment_tolerance": (np.deg2rad(4.0), np.deg2rad(14.0), "linear"),
    "display_reading_time": (1.0, 3.0, "log"),
}
"""The population of the adaptive person (environment v1): :data:`POPULATION`'s, with the
alignment by eye calibrated (above). The same draws in the same order: a seed is the same person
in both, but for these."""
POPULATIONS = {"fixed": POPULATION, "adaptive": ADAPTIVE_POPULATION}
"""Each model of the person's population (``drill_env.human.operator.OPERATOR_MODELS``)."""
DEFAULT_OPERATOR_MODEL = "adaptive"
"""The person a seed gives unless asked otherwise: the one who answers the controller (environment
v1); "fixed" is the person of environment v0 and of the results made with it."""


def sample_parameters(seed: int, model: str = DEFAULT_OPERATOR_MODEL) -> OperatorParameters:
    """A person from the population of ``model`` (:data:`POPULATIONS`); the same seed gives the
    same person."""
    if model not in POPULATIONS:
        raise BadValueError(f"operator model must be one of {sorted(POPULATIONS)}, got {model!r}")
    check_unsealed(int(seed))
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x0DE7]))
    values: dict[str, float] = {}
    for name, (low, high, scale) in POPULATIONS[model].items():
        if scale == "log":
            values[name] = float(np.exp(rng.uniform(np.log(low), np.log(high))))
        else:
            values[name] = float(rng.uniform(low, high))
    return OperatorParameters(**values)
