"""The benchmark runs and reports consistent figures (its speed targets are read off its output,
never asserted here: these machines are noisy)."""

from __future__ import annotations

from drill_env import bench


def test_benchmark_reports_consistent_figures() -> None:
    figures = bench.measure(ticks=2000, rounds=1)
    for name in ("loop_ticks_per_s", "guarded_ticks_per_s", "task_ticks_per_s", "raw_steps_per_s"):
        assert figures[name] > 0.0, name
    # The ratios are the rates' own (the core loop now runs near raw mj_step, so which of the
    # two is faster in one short noisy round is not a fact to assert).
    assert figures["ratio"] == figures["loop_ticks_per_s"] / figures["raw_steps_per_s"]
    assert figures["task_ratio"] == figures["task_ticks_per_s"] / figures["raw_steps_per_s"]
    assert figures["adaptive_task_ratio"] == figures["adaptive_task_ticks_per_s"] / figures["raw_steps_per_s"]
    assert figures["real_time_factor"] == figures["loop_ticks_per_s"] * 0.001
    # The compiled tick alone costs something, so the ceiling it sets on the core loop is below 1.
    assert figures["tick_alone_us"] > 0.0
    assert 0.0 < figures["ceiling_ratio"] < 1.0
