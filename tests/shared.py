"""Results that the tests of one run share between pytest-xdist's workers, computed once.

A many-episode test split into parallel chunks (``tests/drill_env/test_safety.py``) and the test
of an aggregate over all their episodes need the same episodes; a run's expensive set-up (a
training run that several tests read) is wanted on every worker that runs one of its tests. Each
result is computed by the first worker that asks for it, under a file lock, pickled into the run's
shared folder (``SharedResults.folder``), and read from there by the others; in one process it is
kept in memory as well. The results are those of seeded, deterministic computations: which
worker computes one changes nothing in it.
"""

from __future__ import annotations

import pickle
import re
import shutil
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout


class SharedResults:
    """Results by key, computed once for all the workers of a test run (``get``, ``get_all``)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.folder.mkdir(parents=True, exist_ok=True)
        self._here: dict[str, Any] = {}

    def path(self, key: str) -> Path:
        """The file of ``key``'s result (a folder of that name for ``folder``'s set-ups)."""
        return self.folder / re.sub(r"[^\w.=-]+", "_", key)

    def get(self, key: str, compute: Callable[[], Any]) -> Any:
        """``key``'s result: computed now if no worker has computed it, else read (waiting for a
        worker that is computing it)."""
        return self._get(key, compute, blocking=True)[1]

    def get_all(self, wanted: Iterable[tuple[str, Callable[[], Any]]]) -> list[Any]:
        """The results of ``(key, compute)`` pairs, in order; those another worker is computing
        meanwhile are waited for last, so that this one computes the rest and never idles first."""
        wanted = list(wanted)
        found: dict[str, Any] = {}
        for key, compute in wanted:
            ready, value = self._get(key, compute, blocking=False)
            if ready:
                found[key] = value
        for key, compute in wanted:
            if key not in found:
                found[key] = self.get(key, compute)
        return [found[key] for key, _ in wanted]

    def folder_for(self, key: str, make: Callable[[Path], None]) -> Path:
        """A folder that ``make(folder)`` fills once for the run (a training run's output, say);
        the tests only read it."""
        folder = self.path(key)

        def build() -> str:
            shutil.rmtree(folder, ignore_errors=True)  # what a worker that failed at it left
            make(folder)
            return str(folder)

        return Path(self.get(f"{key}.done", build))

    def _get(self, key: str, compute: Callable[[], Any], blocking: bool) -> tuple[bool, Any]:
        if key in self._here:
            return True, self._here[key]
        path = self.path(key).with_name(self.path(key).name + ".pkl")
        lock = FileLock(f"{path}.lock")
        try:
            lock.acquire(timeout=-1 if blocking else 0)
        except Timeout:
            return False, None
        try:
            if path.exists():
                value = pickle.loads(path.read_bytes())
            else:
                value = compute()
                partial = path.with_name(path.name + ".partial")
                partial.write_bytes(pickle.dumps(value))
                partial.replace(path)  # whole or absent, for a reader without the lock
        finally:
            lock.release()
        self._here[key] = value
        return True, value
