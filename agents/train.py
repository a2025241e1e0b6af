"""Train a policy that sets the admittance damping, with stable-baselines3.

    python -m agents.train --algo ppo [--timesteps N] [--n-envs 2] [--seed 0] [--hyperparams FILE]
                           [--env-kwargs key=value ...] [--residual] [--out DIR] [--held-out 20]
    python -m agents.train --out DIR --resume [--timesteps N]
    python -m agents.train --algo ppo --optimize --n-trials N [--storage URL] [--study-name NAME]

rl-baselines3-zoo's conventions, written with SB3 directly (``docs/learning.md`` says what this
command does that the zoo's does not):
hyperparameters from YAML (``agents/hyperparams/<algo>.yml``, overridden by ``--hyperparams``),
``VecNormalize`` saved with the model, checkpoints, evaluation on validation people with the best
model kept, TensorBoard, SB3's progress bar, and an Optuna search (``agents.training.search``).

Training operators are drawn anew at every episode from the training population (seeds below
900 000); every evaluation meets the same validation people (900 000 to 999 999); the held-out
people (from 1 000 000) are met only by ``--held-out``, after training, by the best model.

One folder per run (``--out``)::

    model.zip, vecnormalize.pkl      the final model and its normalisation
    best/                            the best model on the validation people, its normalisation
    checkpoints/                     every --checkpoint-freq steps (what --resume starts from)
    evaluations.npz                  every evaluation: returns, lengths, E_tot, holes, stops
    validation_reference.yml         the paper's schedule on the same validation people
    learning_curve.png               training episodes and validations against steps
    tensorboard/, progress*.csv      SB3's logs (tensorboard --logdir DIR/tensorboard)
    monitor/                         one row per training episode, per worker
    args.yml, config.yml             the resolved arguments; hyperparameters, env keywords, residual
    command.txt, run.yml             the command as typed; version, commit
    held_out.md, held_out.csv        with --held-out: the best model beside the paper's schedule

``--resume`` continues a killed run from its newest checkpoint with its recorded arguments: the
step count, the normalisation statistics, the evaluation record (and SAC's replay buffer) go on.
A Ctrl-C or SIGTERM saves a checkpoint before ending.

Malformed YAML, an unknown algorithm, hyperparameter or env keyword, a folder holding another run:
one line naming it, exit code 2.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from agents.reporting.learning_curves import plot_learning_curve
from agents.training.build import resolve
from agents.training.config import ALGORITHM_NAMES, UsageError
from agents.training.model import make_callbacks, make_model
from agents.training.resume import check_resume_flags, newest_checkpoint
from agents.training.run_folder import final_comparison, record_run, report_timing, save_final
from agents.training.search import search

COMMAND = "agents.train"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", default="ppo", choices=ALGORITHM_NAMES, help="stable-baselines3 algorithm")
    parser.add_argument(
        "--timesteps", type=int, default=None, help="training steps (default: the YAML's n_timesteps)"
    )
    parser.add_argument("--n-envs", type=int, default=None, help="parallel envs (default: the YAML's n_envs)")
    parser.add_argument(
        "--vec-env",
        default="auto",
        choices=("auto", "dummy", "subproc", "overlapped"),
        help="auto: overlapped for 2 envs or more (the first env in this process, the rest in "
        "workers, stepped at once), DummyVecEnv for 1",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--hyperparams", type=Path, default=None, help="YAML overriding agents/hyperparams/ALGO.yml"
    )
    parser.add_argument(
        "--env-kwargs",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="env keywords, values as YAML (guidance=false policy_hz=10 control_mass=true)",
    )
    parser.add_argument("--residual", action="store_true", help="the action scales the paper's schedule")
    parser.add_argument("--residual-factor", type=float, default=2.0, help="bound of the damping factor")
    parser.add_argument("--residual-mass-factor", type=float, default=5.0, help="bound of the mass factor")
    parser.add_argument(
        "--residual-floor-phases",
        nargs="+",
        default=[],
        metavar="PHASE",
        help="guidance phases where the factors may raise the base schedule but not lower it (align drill)",
    )
    parser.add_argument(
        "--residual-hold-phases",
        nargs="+",
        default=[],
        metavar="PHASE",
        help="guidance phases where the base schedule holds whatever the policy asks (near align)",
    )
    parser.add_argument(
        "--residual-speed-shield",
        type=float,
        default=0.0,
        metavar="M_PER_S",
        help="tip speed above which the factors may raise the base schedule but not lower it (0: none)",
    )
    parser.add_argument(
        "--residual-base",
        type=Path,
        default=None,
        metavar="SCHEDULE",
        help="a tuned schedule file (tuning's schedule.json) the residual scales instead of the paper's",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="run folder (default: runs/learned/ALGO-seedSEED)"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its last checkpoint"
    )
    parser.add_argument(
        "--eval-freq", type=int, default=50_000, help="training steps between evaluations (0: none)"
    )
    parser.add_argument("--eval-episodes", type=int, default=10, help="validation episodes per evaluation")
    parser.add_argument(
        "--checkpoint-freq", type=int, default=50_000, help="training steps between checkpoints"
    )
    parser.add_argument(
        "--held-out", type=int, default=0, help="held-out operators for the final comparison (0: none)"
    )
    parser.add_argument(
        "--compare",
        nargs="*",
        default=[],
        metavar="SPEC",
        help="more policies for the held-out table, as load_policy specs (tuned:PATH, ppo:PATH)",
    )
    parser.add_argument("--progress-bar", action=argparse.BooleanOptionalAction, default=True)
    parser.add_argument("--verbose", type=int, default=1, help="0: quiet, 1: SB3's tables")
    parser.add_argument(
        "--torch-threads", type=int, default=1, help="torch's threads (the envs use the cores)"
    )
    search = parser.add_argument_group("hyperparameter search (agents.training.search)")
    search.add_argument("--optimize", action="store_true", help="search the hyperparameters with Optuna")
    search.add_argument("--n-trials", type=int, default=20, help="trials this process adds")
    search.add_argument(
        "--storage", default=None, help="Optuna URL or .journal path (default: journal in --out)"
    )
    search.add_argument("--study-name", default=None, help="default: drill-learn-ALGO")
    search.add_argument("--sampler", default="tpe", choices=("tpe", "random"))
    search.add_argument("--pruner", default="median", choices=("median", "none"))
    return parser


def check_args(args: argparse.Namespace) -> None:
    for name, low in (
        ("eval_freq", 0),
        ("eval_episodes", 1),
        ("checkpoint_freq", 1),
        ("held_out", 0),
        ("n_trials", 1),
        ("torch_threads", 1),
    ):
        if getattr(args, name) < low:
            raise UsageError(f"--{name.replace('_', '-')} must be at least {low}, got {getattr(args, name)}")
    for name in ("timesteps", "n_envs"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise UsageError(f"--{name.replace('_', '-')} must be at least 1, got {value}")
    if args.residual_factor < 1.0 or args.residual_mass_factor < 1.0:
        raise UsageError("--residual-factor and --residual-mass-factor must be at least 1")
    if args.out is None:
        args.out = Path("runs/learned") / (
            f"{args.algo}-search" if args.optimize else f"{args.algo}-seed{args.seed}"
        )
    if args.study_name is None:
        args.study_name = f"drill-learn-{args.algo}"


def _raise_on_sigterm(signum, frame) -> None:
    raise KeyboardInterrupt


def train(args: argparse.Namespace, argv: list[str], extra_callbacks: tuple = ()) -> int:
    """A training run as ``args`` says (new or resumed); the exit code. ``extra_callbacks`` are
    SB3 callbacks to run beside the project's (tests record actions with one)."""
    import torch

    torch.set_num_threads(args.torch_threads)
    out: Path = args.out
    resume_from = newest_checkpoint(out, args, argv) if args.resume else None
    if resume_from is None and ((out / "args.yml").exists() or (out / "checkpoints").exists()):
        raise UsageError(f"{out} holds a run already: continue it with --resume, or choose another --out")
    run = resolve(args)
    record_run(out, COMMAND, args, argv, run, resumed=resume_from is not None)
    start_steps = resume_from[0] if resume_from is not None else 0
    if start_steps >= run["timesteps"]:
        print(f"{out}: the run has its {run['timesteps']} steps already (checkpoint at {start_steps})")
        return 0
    model, train_env, eval_env = make_model(args, run, resume_from)
    checkpoints, callbacks = make_callbacks(args, run, eval_env, start_steps, extra_callbacks)
    previous = signal.signal(signal.SIGTERM, _raise_on_sigterm)
    started = time.monotonic()
    try:
        model.learn(
            run["timesteps"] - start_steps,
            callback=callbacks,
            reset_num_timesteps=resume_from is None,
            progress_bar=args.progress_bar,
        )
    except KeyboardInterrupt:
        path = checkpoints.save()
        plot_curve(args, run)
        print(
            f"\ninterrupted at {model.num_timesteps} steps; saved {path}; continue with: "
            f"python -m agents.train --out {out} --resume",
            file=sys.stderr,
        )
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    elapsed = time.monotonic() - started
    model.logger.dump(model.num_timesteps)  # the last update's losses, recorded after the last dump
    checkpoints.save()
    save_final(model, out)
    train_env.close()
    eval_env.close()
    report_timing(out, model.num_timesteps - start_steps, start_steps, elapsed)
    plot_curve(args, run)
    if args.held_out > 0:
        final_comparison(args, run, out)
    return 0


def plot_curve(args: argparse.Namespace, run: dict) -> None:

    residual = " residual" if run["residual"] else ""
    plot_learning_curve(args.out, f"{args.algo.upper()}{residual} on drill_env ({args.out.name})")


def main(argv: list[str] | None = None, extra_callbacks: tuple = ()) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        check_args(args)
        if args.resume:
            check_resume_flags(argv)
        if args.optimize:
            return search(args, argv)
        return train(args, argv, extra_callbacks)
    except UsageError as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
