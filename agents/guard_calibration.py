"""The stability guard's calibration cases, on training operators only (``docs/guard.md``).

    python -m agents.guard_calibration paper              # paper's schedule, seeds 8-39, guidance
    python -m agents.guard_calibration paper-without      # the same without guidance, seeds 8-23
    python -m agents.guard_calibration 600                # PaperSchedule(drill_damping=600), 0-7
    python -m agents.guard_calibration random             # a seeded random policy, 20 episodes
    python -m agents.guard_calibration 300 --guard '{"contact_speed": 0.08}'
    python -m agents.guard_calibration paper --operators 40 200   # more training operators
    python -m agents.guard_calibration paper-runs --operators 8 120  # the onset's wait, unguarded
    python -m agents.guard_calibration random --episodes 60
    python -m agents.guard_calibration random --episodes 60 --seed-each-episode
    python -m agents.guard_calibration random --seed-each-episode --safety-limits '{"oscillation_power": 1e9}'

Each case runs the guarded policy (``--guard``: ``StabilityGuard`` keywords as JSON) through the
env as ``agents.evaluation.episodes.run_episode`` does (policy_hz 10, episode seed 100 x the operator) and
prints, per operator, how the session ended, the guard's time and, for the paper's schedule, the
change of E_tot against the same session unguarded. Every figure of the guard's calibration in
``drill_env/sim/guard/`` and ``docs/guard.md`` is one of these lines; held-out operators are
never run here (``tests/drill_env/sim/test_guard.py`` judges on them).

The random case draws its actions as the test does, from one seeded action space for the whole
run, so an episode that ends early shifts the actions of every later one: two variants of the law
then meet different episodes after their first difference. ``--seed-each-episode`` reseeds the
actions at each episode (seed 1000 + the episode), so that a variant's episodes compare one for
one with another's.
"""

from __future__ import annotations

import argparse
import json

import drill_env
from agents.evaluation.episodes import Episode, play_episode, run_episode
from agents.policies.paper import PaperSchedule
from drill_env.errors import BadValueError
from drill_env.human import VALIDATION_SEED_START, sample_operator
from drill_env.sim.guard import StabilityGuard
from drill_env.sim.safety import checked_safety_limits
from drill_env.task.guidance import Phase

CASES = ("paper", "paper-without", "paper-runs", "600", "300", "random")


def longest_measure_runs(operators: range) -> None:
    """Print, per operator, the longest run of the oscillation measure's condition in the paper's
    schedule's session with guidance, unguarded: at the sheet's face (drilling, the tip within
    10 mm of the sheet, the guard's ``contact_distance``) and elsewhere; then the longest at the
    face of the sessions that end done. The guard's ``onset`` must lie above it, so that the
    paper's own stable contacts ring out untouched."""
    import gymnasium as gym

    contact_distance = StabilityGuard().contact_distance
    longest_at_face = []
    for operator in operators:
        # Its own env (not the evaluation's shared ones): its task is instrumented below.
        env = gym.make(drill_env.ENV_ID, guidance=True, operator=sample_operator(operator)).unwrapped
        task = env.task
        longest = {"face": 0.0, "elsewhere": 0.0}
        advance = task.advance

        def tick_by_tick(n_ticks: int, advance=advance, task=task, longest=longest) -> None:
            # The env advances 100 ticks a step; the longest run is read after every one.
            for _ in range(n_ticks):
                advance(1)
                cell = task.cell
                at_face = task.phase == Phase.DRILL and cell.sheet_distance < contact_distance
                where = "face" if at_face else "elsewhere"
                longest[where] = max(longest[where], cell.oscillation_run_time)
                if task.finished:
                    break

        task.advance = tick_by_tick
        record, _ = play_episode(env, PaperSchedule(), Episode(operator, operator * 100))
        env.close()
        if record["termination"] == "done":
            longest_at_face.append(longest["face"])
        print(
            f"operator {operator}: {record['termination']}, longest run at the face {longest['face']:.3f} s, "
            f"elsewhere {longest['elsewhere']:.3f} s"
        )
    print(
        f"longest at the face over the {len(longest_at_face)} of {len(operators)} sessions drilled to "
        f"the end: {max(longest_at_face, default=0.0):.3f} s"
    )


def guarded_sessions(
    case: str,
    guard,
    operators: range | None = None,
    episodes: int = 20,
    seed_each_episode: bool = False,
    safety_limits: dict | None = None,
) -> None:
    """Print the case's sessions, guarded by ``guard``, one line each, then a count; ``operators``
    replaces the case's own (population seeds, training ones only)."""

    if case == "paper-runs":
        longest_measure_runs(range(8, 40) if operators is None else operators)
        return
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

        # As tests/drill_env/sim/test_guard.py's random policy, on training operators.
        env = gym.make(
            drill_env.ENV_ID,
            stability_guard=guard,
            time_limit=30.0,
            population="training",
            safety_limits=safety_limits,
        )
        env.action_space.seed(0)
        endings: list[str] = []
        for episode in range(episodes):
            env.reset(seed=episode)
            if seed_each_episode:
                env.action_space.seed(1000 + episode)
            while True:
                _, _, terminated, truncated, info = env.step(env.action_space.sample())
                if terminated or truncated:
                    break
            endings.append(str(info["termination"]))
            if endings[-1] != "time_limit":
                print(f"episode {episode}: {endings[-1]} at {info['time']:.2f} s")
        env.close()
        counts = {name: endings.count(name) for name in sorted(set(endings))}
        print(f"random policy, {episodes} episodes:", counts)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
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
    parser.add_argument(
        "--episodes", type=int, default=20, help="episodes of the random case (default: 20, as the test)"
    )
    parser.add_argument(
        "--seed-each-episode",
        action="store_true",
        help="random case: reseed the actions at each episode (1000 + episode): variants compare one for one",
    )
    parser.add_argument(
        "--safety-limits",
        help="random case: the env's safety_limits as JSON, e.g. '{\"oscillation_power\": 1e9}' to see "
        "how an episode would go on past the oscillation stop",
    )
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")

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
    if args.seed_each_episode and args.case != "random":
        parser.error("--seed-each-episode: only the random case draws random actions")
    safety_limits = None
    if args.safety_limits is not None:
        if args.case != "random":
            parser.error("--safety-limits: only the random case takes them")

        try:
            safety_limits = checked_safety_limits(json.loads(args.safety_limits))
        except (ValueError, TypeError, BadValueError) as error:
            parser.error(f"--safety-limits: {error}")
    guarded_sessions(args.case, guard, operators, args.episodes, args.seed_each_episode, safety_limits)


if __name__ == "__main__":
    main()
