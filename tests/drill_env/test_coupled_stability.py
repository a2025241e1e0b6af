"""A person holding the cell: the discrete-time linear model against continuous-time results worked
by hand, and the simulated map against it on the points where both must agree."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from drill_env.coupled_loop import CoupledLoop
from drill_env.coupled_stability import main
from drill_env.errors import BadValueError


def _ideal_robot(**hand: float) -> CoupledLoop:
    """A robot that follows its reference closely: 1 kg on a critically damped 100 Hz servo
    (3 ms behind), rigid, no latency, no filter."""
    mass = 1.0
    stiffness = mass * (2.0 * np.pi * 100.0) ** 2
    return CoupledLoop(
        rotor_mass=mass,
        link_mass=1e-9,
        servo_stiffness=stiffness,
        servo_damping=2.0 * np.sqrt(stiffness * mass),
        spring_stiffness=float("inf"),
        spring_damping=0.0,
        latency_ticks=0,
        filter_length=1,
        **hand,
    )


def test_an_ideal_robot_held_by_a_spring_rings_as_the_rendered_mass_on_it() -> None:
    """Rendered m_v, b_v with a hand of stiffness k_h and damping b_h: the poles of
    m_v s^2 + (b_v + b_h) s + k_h, by hand, e^{s dt} per tick. The loop's lag, about 5 ms (the
    servo's 3 ms, a tick of sensing and one of reference), takes k_h T ~ 4 N s/m off the
    damping: 7 % of the decay rate here."""
    virtual_mass, virtual_damping, k_h, b_h = 20.0, 40.0, 800.0, 20.0
    loop = _ideal_robot(hand_mass=0.0, hand_damping=b_h, hand_stiffness=k_h)
    eigenvalues = np.linalg.eigvals(loop.tick_matrix(virtual_mass, virtual_damping))
    oscillatory = eigenvalues[np.abs(eigenvalues.imag) > 1e-6]
    pole = np.log(oscillatory[np.argmax(np.abs(oscillatory))]) / loop.dt
    decay = (virtual_damping + b_h) / (2.0 * virtual_mass)
    frequency = np.sqrt(k_h / virtual_mass - decay**2)
    assert abs(pole.imag) == pytest.approx(frequency, rel=0.02)
    assert -pole.real == pytest.approx(decay, rel=0.1)
    assert -pole.real < decay


def test_a_pure_spring_limb_is_never_stable_behind_a_delay_and_damping_makes_it_so() -> None:
    """Keemink et al. 2018 section 5.3.3: an undamped spring for a limb and no admittance damping
    is unstable with any lag; the limb's damping brings it back (PARAMETERS.md 1.4)."""
    loop = CoupledLoop(
        rotor_mass=27.0,
        link_mass=6.0,
        servo_stiffness=2e5,
        servo_damping=5e3,
        spring_stiffness=1.5e5,
        spring_damping=250.0,
        hand_mass=0.0,
        hand_damping=0.0,
        hand_stiffness=1000.0,
    )
    assert loop.spectral_radius(50.0, 0.0) > 1.0
    damped = CoupledLoop(**{**loop.__dict__, "hand_damping": 60.0})
    assert damped.spectral_radius(50.0, 30.0) < 1.0
    with pytest.raises(BadValueError, match="hand_stiffness"):
        CoupledLoop(**{**loop.__dict__, "hand_stiffness": -1.0})


@pytest.mark.slow
def test_the_map_command_agrees_with_the_linear_model_where_it_must(tmp_path) -> None:
    """At 300 N s/m a 5 kg mass held by a 1000 N/m grasp is stable in both; at 30 N s/m a
    4000 N/m grasp oscillates at 100 kg in both; the largest stable grasp at 5 kg and 30 N s/m
    within 30 % (results/coupled_stability: 2053 simulated, 1979 linear)."""
    out = tmp_path / "map"
    main(
        [
            "--damping", "30", "300", "--grasp-stiffness", "1000", "4000",
            "--boundary-mass", "5", "--boundary-damping", "30", "--out", str(out),
        ]
    )  # fmt: skip
    with open(out / "minimum_mass.csv") as handle:
        rows = {(float(r["damping"]), float(r["grasp_stiffness"])): r for r in csv.DictReader(handle)}
    assert float(rows[300.0, 1000.0]["simulated"]) == float(rows[300.0, 1000.0]["linear"]) == 5.0
    assert float(rows[30.0, 4000.0]["simulated"]) == float(rows[30.0, 4000.0]["linear"]) == float("inf")
    with open(out / "largest_grasp_stiffness.csv") as handle:
        (boundary,) = list(csv.DictReader(handle))
    assert float(boundary["simulated"]) == pytest.approx(float(boundary["linear"]), rel=0.3)
    assert (out / "coupled_stability.png").stat().st_size > 10_000
    assert (out / "command.txt").read_text().startswith("python -m drill_env.coupled_stability")
