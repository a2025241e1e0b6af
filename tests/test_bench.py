"""The benchmark runs and reports its figures (its speed targets are read off its output, not tested)."""

from __future__ import annotations

from drill_env import bench


def test_benchmark_reports_positive_consistent_figures() -> None:
    figures = bench.measure(ticks=500, rounds=1)
    assert figures["loop_ticks_per_s"] > 0 and figures["raw_steps_per_s"] > 0
    assert figures["task_ticks_per_s"] > 0
    assert figures["ratio"] == figures["loop_ticks_per_s"] / figures["raw_steps_per_s"]
    assert figures["task_ratio"] == figures["task_ticks_per_s"] / figures["raw_steps_per_s"]
    assert figures["real_time_factor"] == figures["loop_ticks_per_s"] * 0.001
