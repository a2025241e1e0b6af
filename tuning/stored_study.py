"""The schedule study in its storage, opened or created with the run's sampler and pruner.

Both the tuning command (``tuning.study``) and the report of a finished study (``tuning.report``)
open a study from a run's arguments; this is where that is done once.
"""

from __future__ import annotations

import argparse

import optuna

from agents.optuna_backend import make_pruner, make_sampler, open_storage
from tuning.objective import OBJECTIVES


def open_study(args: argparse.Namespace, sampler_seed: int) -> tuple[optuna.Study, bool]:
    """The study, and whether this call created it. Creation is atomic in every storage (the
    study name is unique), so of several machines started at once exactly one creates the study
    and enqueues the paper's schedule."""
    storage = open_storage(args.storage, args.out)
    options = dict(
        storage=storage,
        study_name=args.study_name,
        directions=["minimize"] * len(OBJECTIVES[args.objectives]),
        sampler=make_sampler(args.sampler, sampler_seed),
        pruner=make_pruner(args.pruner),
    )
    try:
        return optuna.create_study(**options, load_if_exists=False), True
    except optuna.exceptions.DuplicatedStudyError:
        return optuna.create_study(**options, load_if_exists=True), False


def load_study(args: argparse.Namespace, sampler_seed: int) -> optuna.Study:
    """The study of a run folder's arguments (created if it does not exist yet)."""
    return open_study(args, sampler_seed)[0]
