"""A trained residual model with floor phases: the same network and normalisation, its factors
kept at 1 or more in the phases named (``agents.policies.residual``, ``floor_phases``).

    python -m agents.floor_model --model results/learned_on_tuned_f15_t025/selected/model.zip \\
        --phases align drill --out results/learned_on_tuned_f15_t025/floored

Why a command and not a retraining: where a learned policy's saving lies (the free motion, the
approach, the retraction) and where its stops come (the alignment and the cut) can be apart, and
then the floor takes away the stops' cause without the saving. The result is a new policy, with
its own files and fingerprint: it is checked on validation people (``agents.safety_check``) as
any other candidate, and a stored episode of the model it came from never stands for it.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from agents.policies.loading import load_policy, statistics_file
from agents.policies.residual import ResidualPolicy, ResidualSpec
from drill_env.errors import BadValueError
from drill_env.runinfo import write_run_info

KEPT_BESIDE = ("config.yml", "args.yml")
"""The run's records beside a model, which the evaluation reads for the env keywords."""


def floor_model(model_file: Path, phases: tuple[str, ...], out: Path, algo: str = "ppo") -> Path:
    """Write ``model_file`` (an ``algo`` model) with its residual's ``floor_phases`` set to
    ``phases`` into ``out``, with its normalisation (``vecnormalize.pkl``, also a checkpoint's) and
    the run's records beside it; the new model's path. The model is read by ``load_policy``, so
    that what it refuses is refused here with the same words."""
    policy = load_policy(f"{algo}:{model_file}")
    if not isinstance(policy, ResidualPolicy):
        raise BadValueError(f"{model_file} has no residual action: floor phases apply to a residual model")
    model = policy.policy.model
    spec = ResidualSpec.from_dict({**policy.spec.to_dict(), "floor_phases": tuple(phases)})
    model.drill_env_run = {**model.drill_env_run, "residual": spec.to_dict()}
    out.mkdir(parents=True, exist_ok=True)
    target = out / "model.zip"
    model.save(target)
    statistics = statistics_file(model_file)
    if statistics is not None:
        shutil.copy2(statistics, out / "vecnormalize.pkl")
    for name in KEPT_BESIDE:
        if (model_file.parent / name).is_file():
            shutil.copy2(model_file.parent / name, out / name)
    return target


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m agents.floor_model", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--model", type=Path, required=True, help="a residual model's zip (agents.train)")
    parser.add_argument("--algo", choices=("ppo", "sac"), default="ppo", help="the model's algorithm")
    parser.add_argument("--phases", nargs="+", required=True, metavar="PHASE", help="e.g. align drill")
    parser.add_argument("--out", type=Path, required=True, help="the new model's folder")
    args = parser.parse_args(argv)
    if not args.model.is_file():
        parser.error(f"--model {args.model} is not a file")
    if (args.out / "model.zip").exists():
        parser.error(f"{args.out} holds a model already; choose another --out")
    try:
        ResidualSpec(floor_phases=tuple(args.phases))  # names the phase that is wrong, first
        target = floor_model(args.model, tuple(args.phases), args.out, args.algo)
    except BadValueError as error:
        parser.error(str(error))
    write_run_info(args.out, "agents.floor_model", args, sys.argv[1:] if argv is None else argv)
    print(f"{target}: {args.model} with floor phases {', '.join(args.phases)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
