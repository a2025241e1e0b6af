"""The evaluation's episodes as files: one JSON per episode as it finishes, so that a run resumes.

An evaluation is a list of jobs (each policy's episodes, and its video) run in worker processes.
Each job writes its own file when it is done, atomically; a re-run skips a job whose file is there
and was made by the same policy (its spec and the hash of its files, ``PolicySource.fingerprint``),
so an interrupted run resumes where it stopped, and a changed policy file is never mixed with the
old one's episodes; nor is an episode of another version of the environment (``drill_env.ENV_ID``:
v1's person is not v0's), which runs again. A job that raises is caught inside its worker and
stored as a failure (the exception and its traceback) in place of its result, so the other
episodes finish; a failure is run again on the next run, since it may have been the machine's and
not the policy's.
"""

from __future__ import annotations

import json
import multiprocessing
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

import drill_env
from agents.evaluation.episodes import Episode, one_thread_per_worker
from agents.evaluation.recorded import run_recorded_episode

CONDITIONS = {"WH": True, "WOH": False}
"""Guidance conditions by the paper's names: with haptic guidance (WH) and without (WOH)."""


@dataclass(frozen=True)
class PolicySource:
    """A policy to evaluate, as worker processes can rebuild it.

    Attributes:
        label: its name in the files, tables and plots.
        spec: what made it (an ``agents.load_policy`` spec, or a description).
        factory: a picklable callable that returns the policy (SB3's ``predict``).
        env_kwargs: the env keywords the policy needs (``control_mass``, ``policy_hz``).
        fingerprint: the spec and the hash of its files; stored episodes must match it.
    """

    label: str
    spec: str
    factory: Callable[[], object]
    env_kwargs: dict = field(default_factory=dict)
    fingerprint: str = ""


_POLICIES: dict[tuple[str, str], object] = {}


def policy_of(source: PolicySource):
    """The policy of ``source``, made once per process (a model loads in seconds)."""
    key = (source.label, source.fingerprint)
    if key not in _POLICIES:
        _POLICIES[key] = source.factory()
    return _POLICIES[key]


class Job(Protocol):
    """What the runner needs of a job: where its result goes, how to run it, how to store it."""

    def path(self, folder: Path) -> Path: ...

    def done(self, folder: Path) -> bool: ...

    def run(self) -> dict: ...

    def store(self, folder: Path, document: dict) -> None: ...


@dataclass(frozen=True)
class PlannedEpisode:
    """One episode of the evaluation: a policy, a guidance condition, an operator and a trial."""

    source: PolicySource
    guidance: str
    operator: int
    trial: int
    seed: int
    keep_trace: bool = False
    """Whether this is the policy's traced episode (its time courses kept for the plots)."""

    @property
    def name(self) -> str:
        return f"{self.source.label} {self.guidance} operator {self.operator} trial {self.trial}"

    def path(self, folder: Path) -> Path:
        return (
            folder
            / "episodes"
            / self.source.label
            / self.guidance
            / f"operator{self.operator}_trial{self.trial}.json"
        )

    def trace_path(self, folder: Path) -> Path:
        return folder / "traces" / f"{self.source.label}_{self.guidance}.npz"

    def done(self, folder: Path) -> bool:
        document = read_document(self.path(folder))
        if document is None or document.get("fingerprint") != self.source.fingerprint:
            return False
        if document.get("env_id") != drill_env.ENV_ID:
            return False
        if document.get("error") is not None:
            return False
        return not self.keep_trace or self.trace_path(folder).is_file()

    def run(self) -> dict:
        """The episode's document; a failure (any exception) becomes its ``error``."""
        started, cpu = time.perf_counter(), time.process_time()
        document: dict = {
            "policy": self.source.label,
            "spec": self.source.spec,
            "fingerprint": self.source.fingerprint,
            "env_id": drill_env.ENV_ID,
            "guidance": self.guidance,
            "operator": self.operator,
            "trial": self.trial,
            "seed": self.seed,
            "env_kwargs": self.env_kwargs,
            "error": None,
        }
        try:
            result = run_recorded_episode(
                policy_of(self.source), Episode(self.operator, self.seed), self.env_kwargs, self.keep_trace
            )
            document.update(result)
        except Exception as error:  # any failure of one episode is that episode's
            document["error"] = f"{type(error).__name__}: {error}"
            document["traceback"] = traceback.format_exc()
        document["wall_seconds"] = time.perf_counter() - started
        document["cpu_seconds"] = time.process_time() - cpu
        return document

    @property
    def env_kwargs(self) -> dict:
        return {**self.source.env_kwargs, "guidance": CONDITIONS[self.guidance]}

    def store(self, folder: Path, document: dict) -> None:
        trace = document.pop("trace", None)
        if trace is not None:
            path = self.trace_path(folder)
            path.parent.mkdir(parents=True, exist_ok=True)
            temporary = path.with_name(path.stem + ".tmp.npz")
            np.savez_compressed(temporary, **trace)
            temporary.replace(path)
        write_document(self.path(folder), document)


def read_document(path: Path) -> dict | None:
    """A stored job's document, or None if it is missing or unreadable (then it runs again: the
    file is written atomically, so only a hand leaves half a file)."""
    if not path.is_file():
        return None
    try:
        document = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return document if isinstance(document, dict) else None


def write_document(path: Path, document: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".tmp")
    temporary.write_text(json.dumps(document, indent=1, default=float, allow_nan=True))
    temporary.replace(path)


def run_jobs(jobs: Sequence[Job], folder: Path, workers: int, progress: str = "episodes") -> list[str]:
    """Run the jobs not done yet (``workers`` processes; in this one for 1), storing each as it
    finishes; the names of those that failed (their files say why)."""
    from tqdm import tqdm

    todo = [job for job in jobs if not job.done(folder)]
    failed: list[str] = []

    def finish(job: Job, document: dict) -> None:
        job.store(folder, document)
        if document.get("error") is not None:
            failed.append(getattr(job, "name", str(job.path(folder))))
            tqdm.write(f"failed: {failed[-1]}: {document['error']}")

    with tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc=progress, unit="job") as bar:
        if workers <= 1 or len(todo) <= 1:
            for job in todo:
                finish(job, job.run())
                bar.update()
            return failed
        # Spawned, not forked: a fork of a process that runs threads (torch's, OpenGL's, a
        # progress bar's) can copy a lock some thread held, and the child waits on it forever.
        pool = ProcessPoolExecutor(
            max_workers=workers,
            initializer=one_thread_per_worker,
            mp_context=multiprocessing.get_context("spawn"),
        )
        try:
            futures = {pool.submit(job.run): job for job in todo}
            for future in as_completed(futures):
                job = futures[future]
                try:
                    document = future.result()
                except BrokenProcessPool as error:
                    # A worker died (killed, out of memory, a crash in compiled code): the jobs
                    # it left unfinished are failures, run again by the next run.
                    document = {"error": f"worker process died: {error}"}
                    _stamp(job, document)
                finish(job, document)
                bar.update()
        except KeyboardInterrupt:
            # Stop at once, not after the queued jobs: what finished is stored, a re-run resumes.
            pool.shutdown(wait=False, cancel_futures=True)
            tqdm.write("interrupted: the finished jobs are kept; the same command resumes")
            raise
        pool.shutdown(wait=True)
    return failed


def _stamp(job: Job, document: dict) -> None:
    """Identify a failure document made in the parent, for a job whose worker died."""
    if isinstance(job, PlannedEpisode):
        document.update(
            policy=job.source.label,
            spec=job.source.spec,
            fingerprint=job.source.fingerprint,
            guidance=job.guidance,
            operator=job.operator,
            trial=job.trial,
            seed=job.seed,
            env_kwargs=job.env_kwargs,
        )
