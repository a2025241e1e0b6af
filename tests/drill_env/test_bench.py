"""The benchmark runs and reports consistent figures (its speed targets are read off its output,
never asserted here: these machines are noisy)."""

from __future__ import annotations

from drill_env import bench


def test_benchmark_reports_consistent_figures() -> None:
    figures = bench.measure(ticks=2000, rounds=1)
    # Each tick holds one physics step and more: the loops cannot beat raw mj_step.
    assert 0.0 < figures["task_ticks_per_s"] < figures["raw_steps_per_s"]
    assert 0.0 < figures["loop_ticks_per_s"] < figures["raw_steps_per_s"]
    assert 0.0 < figures["task_ratio"] < 1.0 and 0.0 < figures["ratio"] < 1.0
    assert figures["real_time_factor"] == figures["loop_ticks_per_s"] * 0.001
