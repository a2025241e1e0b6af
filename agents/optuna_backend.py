"""Optuna for both searches (``tuning.study``'s schedules, ``agents.train --optimize``'s
hyperparameters): where a study lives, what happens to the trials of a worker that died, and the
samplers and pruners.

* No ``--storage``: Optuna's journal file ``study.journal`` in the run folder, embedded, no
  server; several worker processes on one machine share it safely (file locks).
* A path ending in ``.journal`` or ``.log``: the same journal, elsewhere.
* Any Optuna RDB URL (``postgresql+psycopg://user:password@host/db``, ``sqlite:///file.db``, ...):
  a study spread over several machines, each running the same ``python -m tuning.study`` command
  with the same ``--storage`` and ``--study-name``.

A worker killed mid-trial (SIGKILL, a lost machine) leaves its trial RUNNING. With an RDB the
workers send heartbeats and Optuna fails a trial whose heartbeat is stale, then
``RetryHeartbeatStaleTrialCallback`` enqueues it again. A journal has no heartbeats, so every trial
records the host and process that runs it (:func:`claim`), and before each trial a worker fails
the RUNNING trials whose process on this host is gone and enqueues their parameters again
(:func:`recover_dead_trials`): the journal's equivalent, for the one machine a journal serves.
Only a trial whose whole point was drawn (:func:`point_drawn`) is enqueued again: a worker killed
between two ``suggest`` calls left part of a point, and a retry of that part would draw the rest
afresh, a new point under an old trial's name. Such a trial is failed and not retried; the sampler
draws its next point as for any other trial.
"""

from __future__ import annotations

import os
import socket
import time
import warnings
from pathlib import Path

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage, RetryHeartbeatStaleTrialCallback
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

HEARTBEAT_INTERVAL = 20
"""Seconds between an RDB worker's heartbeats."""
GRACE_PERIOD = 120
"""Seconds without a heartbeat after which an RDB trial counts as its worker's death."""
MAX_RETRY = 2
"""How often a trial of a dead worker is run again before it stays failed."""

SCHEMA_ATTEMPTS = 4
"""Tries at opening a fresh database whose tables another worker is creating at the same time."""

_JOURNAL_SUFFIXES = (".journal", ".log")


class StorageError(RuntimeError):
    """The storage cannot be opened (unreachable server, bad URL, unreadable journal)."""


def describe(storage: str | None, out: Path) -> str:
    """The storage as written in ``study.yml``: the URL, or the journal file's path."""
    if storage is None:
        return str(out / "study.journal")
    return storage


def is_journal(storage: str) -> bool:
    return "://" not in storage and storage.endswith(_JOURNAL_SUFFIXES)


def open_storage(storage: str | None, out: Path) -> BaseStorage:
    """The Optuna storage for ``--storage`` (see the module docstring); a clear
    :class:`StorageError` when it cannot be opened."""
    target = describe(storage, out)
    if is_journal(target):
        path = Path(target)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            return JournalStorage(JournalFileBackend(str(path)))
        except Exception as error:
            raise StorageError(f"cannot open the journal file {path}: {error}") from error
    if "://" not in target:
        raise StorageError(
            f"storage {target!r} is neither an Optuna database URL (e.g. postgresql+psycopg://user@host/db, "
            "sqlite:///study.db) nor a journal file path ending in .journal or .log"
        )
    import sqlalchemy.exc

    for attempt in range(SCHEMA_ATTEMPTS):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return RDBStorage(
                    url=target,
                    heartbeat_interval=HEARTBEAT_INTERVAL,
                    grace_period=GRACE_PERIOD,
                    failed_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY),
                    engine_kwargs={"pool_pre_ping": True},
                )
        except (sqlalchemy.exc.IntegrityError, sqlalchemy.exc.ProgrammingError) as error:
            # Workers started at once on a fresh database race to create Optuna's tables (the
            # loser's CREATE TABLE fails: a duplicate row, or PostgreSQL's "relation ... already
            # exists"); it finds them made on its next try.
            racing = isinstance(error, sqlalchemy.exc.IntegrityError) or "already exists" in str(error)
            if not racing or attempt == SCHEMA_ATTEMPTS - 1:
                raise StorageError(f"cannot open the storage {_hide_password(target)}: {error}") from error
            time.sleep(1.0 + attempt)
        except Exception as error:
            raise StorageError(f"cannot open the storage {_hide_password(target)}: {error}") from error
    raise AssertionError("unreachable")


def _hide_password(url: str) -> str:
    scheme, sep, rest = url.partition("://")
    if "@" in rest and ":" in rest.split("@", 1)[0]:
        user = rest.split("@", 1)[0].split(":", 1)[0]
        return f"{scheme}{sep}{user}:***@{rest.split('@', 1)[1]}"
    return url


def _process_start(pid: int) -> str | None:
    """The kernel's start time of process ``pid`` (field 22 of /proc/PID/stat), so that a pid
    reused by a newer process is not mistaken for the worker."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return fields[19]
    except (OSError, IndexError):
        return None


def claim(trial: optuna.trial.Trial) -> None:
    """Record which process runs ``trial`` (for :func:`recover_dead_trials`)."""
    pid = os.getpid()
    trial.set_user_attr("worker", {"host": socket.gethostname(), "pid": pid, "start": _process_start(pid)})


POINT_DRAWN = "point_drawn"
"""The user attribute that says a trial's whole point has been drawn (its every ``suggest`` done)."""


def point_drawn(trial: optuna.trial.Trial) -> None:
    """Record that ``trial`` has drawn its whole point, so that a retry repeats all of it."""
    trial.set_user_attr(POINT_DRAWN, True)


def _alive(worker: dict) -> bool:
    pid = int(worker.get("pid", -1))
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    started = worker.get("start")
    return started is None or _process_start(pid) in (None, started)


def recover_dead_trials(study: optuna.Study) -> list[int]:
    """Fail the RUNNING trials whose worker process on this host is gone, and enqueue their
    parameters again (at most ``MAX_RETRY`` times per original trial); the numbers failed."""
    if not isinstance(study._storage, JournalStorage):
        return []  # RDB storages: heartbeats do this (see the module docstring).
    host = socket.gethostname()
    failed = []
    trials = study.get_trials(deepcopy=False)
    for trial in trials:
        worker = trial.user_attrs.get("worker")
        if trial.state != TrialState.RUNNING or not isinstance(worker, dict) or worker.get("host") != host:
            continue
        if _alive(worker):
            continue
        try:
            study._storage.set_trial_system_attr(trial._trial_id, "fail_reason", "its worker process died")
            study._storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
        except Exception:
            continue  # another worker failed it first
        failed.append(trial.number)
        original = trial.user_attrs.get("retry_of", trial.number)
        retries = sum(1 for t in trials if t.user_attrs.get("retry_of") == original)
        if retries < MAX_RETRY and trial.user_attrs.get(POINT_DRAWN):
            study.enqueue_trial(trial.params, user_attrs={"retry_of": original}, skip_if_exists=False)
    return failed


SAMPLERS = ("tpe", "cmaes", "nsgaii", "random")
PRUNERS = ("median", "halving", "none")


def make_sampler(name: str, seed: int, startup_trials: int = 10) -> optuna.samplers.BaseSampler:
    """The sampler named ``name`` (one of ``SAMPLERS``); constraints are read from
    ``trial.set_constraint`` by TPE and NSGA-II. ``startup_trials``: TPE's random trials first."""
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=startup_trials)
    if name == "cmaes":
        # CMA-ES ignores constraints; infeasible trials still never become the best (Optuna's
        # best_trial is the best feasible one).
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=5, warn_independent_sampling=False)
    if name == "nsgaii":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=20)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise ValueError(f"unknown sampler {name!r}; the samplers are {', '.join(SAMPLERS)}")


def make_pruner(name: str, warmup_steps: int = 1) -> optuna.pruners.BasePruner:
    """The pruner named ``name`` (one of ``PRUNERS``); a trial is compared with the others' median
    only after ``warmup_steps`` reports (the median pruner) and after 5 trials have finished."""
    if name == "median":
        return optuna.pruners.MedianPruner(n_startup_trials=5, n_warmup_steps=warmup_steps)
    if name == "halving":
        return optuna.pruners.SuccessiveHalvingPruner(min_resource=2, reduction_factor=2)
    if name == "none":
        return optuna.pruners.NopPruner()
    raise ValueError(f"unknown pruner {name!r}; the pruners are {', '.join(PRUNERS)}")
