"""The stability guard's calibration cases, on training operators only (``docs/guard.md``).

    python -m agents.guard_calibration paper              # paper's schedule, seeds 8-39, guidance
    python -m agents.guard_calibration paper-without      # the same without guidance, seeds 8-23
    python -m agents.guard_calibration 600                # PaperSchedule(drill_damping=600), 0-7
    python -m agents.guard_calibration random             # a seeded random policy, 20 episodes
    python -m agents.guard_calibration 300 --guard '{"contact_speed": 0.08}'
    python -m agents.guard_calibration paper --operators 40 200   # more training operators

Each case runs the guarded policy (``--guard``: ``StabilityGuard`` keywords as JSON) through the
env as ``agents.evaluation.run_episode`` does (policy_hz 10, episode seed 100 x the operator) and
prints, per operator, how the session ended, the guard's time and, for the paper's schedule, the
change of E_tot against the same session unguarded. Every figure of the guard's calibration in
``drill_env/sim/guard.py`` and ``docs/guard.md`` is one of these lines; held-out operators are
never run here (``tests/test_guard.py`` judges on them).
"""

from __future__ import annotations

import argparse
import json

CASES = ("paper", "paper-without", "600", "300", "random")


def guarded_sessions(case: str, guard, operators: range | None = None) -> None:
    """Print the case's sessions, guarded by ``guard``, one line each, then a count; ``operators``
    replaces the case's own (population seeds, training ones only)."""
    from agents.baseline import PaperSchedule
    from agents.evaluation import Episode, run_episode

    if case in ("paper", "paper-without"):
        guidance = case == "paper"
        if operators is None:
            operators = range(8, 40) if guidance else range(8, 24)
        acted = 0
        for operator in operators:
            episode = Episode(operator, operator * 100)
            bare = run_episode(PaperSchedule(), episode, {"guidance": guidance})
            guarded = run_episode(PaperSchedule(), episode, {"guidance": guidance, "stability_guard": guard})
            change = 100.0 * (guarded["E_tot"] - bare["E_tot"]) / bare["E_tot"]
            acted += guarded["guard_time"] > 0.0
            print(
                f"operator {operator}: unguarded {bare['termination']}, guarded {guarded['termination']}, "
                f"guard_time {guarded['guard_time']:.3f} s, E_tot {change:+.2f} %, instability "
                f"{bare['instability']:.4f} -> {guarded['instability']:.4f} N^2"
            )
        print(f"the guard acted on {acted} of {len(operators)} operators")
    elif case in ("600", "300"):
        policy = PaperSchedule(drill_damping=float(case))
        for operator in range(8) if operators is None else operators:
            result = run_episode(
                policy, Episode(operator, operator * 100), {"guidance": True, "stability_guard": guard}
            )
            print(
                f"operator {operator}: {result['termination']}, holes {result['holes_drilled']:.0f}/"
                f"{result['holes_total']:.0f}, instability {result['instability']:.4f} N^2, "
                f"guard_time {result['guard_time']:.2f} s"
            )
    else:
        import gymnasium as gym

        import drill_env

        # As tests/test_guard.py's random policy, on training operators.
        env = gym.make(drill_env.ENV_ID, stability_guard=guard, time_limit=30.0, population="training")
        env.action_space.seed(0)
        endings: list[str] = []
        for episode in range(20):
            env.reset(seed=episode)
            while True:
                _, _, terminated, truncated, info = env.step(env.action_space.sample())
                if terminated or truncated:
                    break
            endings.append(str(info["termination"]))
        env.close()
        print("random policy, 20 episodes:", {name: endings.count(name) for name in sorted(set(endings))})


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", choices=CASES)
    parser.add_argument(
        "--guard", default="{}", help="StabilityGuard keywords as JSON (default: its defaults)"
    )
    parser.add_argument(
        "--operators",
        nargs=2,
        type=int,
        metavar=("START", "STOP"),
        help="population seeds START..STOP-1 instead of the case's own (training seeds only)",
    )
    args = parser.parse_args(argv)
    from drill_env.human import VALIDATION_SEED_START
    from drill_env.sim.guard import StabilityGuard

    operators = None
    if args.operators is not None:
        start, stop = args.operators
        if not 0 <= start < stop <= VALIDATION_SEED_START:
            parser.error(
                f"--operators {start} {stop}: must satisfy 0 <= START < STOP <= {VALIDATION_SEED_START} "
                "(training operators only: the guard is judged on held-out ones)"
            )
        if args.case == "random":
            parser.error("--operators: the random case draws its operators from the training population")
        operators = range(start, stop)

    try:
        keywords = json.loads(args.guard)
        if not isinstance(keywords, dict):
            raise ValueError("not an object")
        guard = StabilityGuard(**keywords)
    except (ValueError, TypeError) as error:
        parser.error(f"--guard: {error}")
    guarded_sessions(args.case, guard, operators)


if __name__ == "__main__":
    main()
