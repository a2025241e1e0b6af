"""Shared fixtures: cells are costly to build (scene compile), so tests share them where they can;
results that several tests on several pytest-xdist workers need are computed once (``shared``);
the slow tests run first.

Under pytest-xdist this file is imported by the controller before it starts the workers, and its
``pytest_configure`` runs a session's first step, which compiles the tick's kernels into numba's
on-disk cache in a fresh clone (about a minute on one core here) and the kernels the person and
the guidance call from Python. The workers, and the commands the tests start, then read the
cache instead of each compiling the same kernels at once. Meanwhile, on the other core, the
modules the tests import from outside the project are byte-compiled (below).
"""

from __future__ import annotations

import os
import subprocess
import sys
from typing import TYPE_CHECKING

import numpy as np
import pytest

from tests import warm_imports
from tests.shared import SharedResults

if TYPE_CHECKING:
    from drill_env.sim.cell import DrillingCell

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering, set before MuJoCo is imported

# Bytecode: the test command installs without byte-compiling (``tests/warm_imports.py`` says
# why), so the run writes what it imports, also where ``PYTHONDONTWRITEBYTECODE`` is set, and so
# do the commands it starts. The controller starts the warm-up before ``pytest_configure``
# compiles the tick (the project is imported there, not here): the two share the two cores.
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
_warm_up = None
if "PYTEST_XDIST_WORKER" not in os.environ and not warm_imports.written():
    _warm_up = subprocess.Popen([sys.executable, "-m", "tests.warm_imports"], stdout=subprocess.DEVNULL)


def pytest_configure(config: pytest.Config) -> None:
    """In the controller, or a run without workers: a session's first step, whose kernels then
    wait in numba's cache (0.2 s once they are there)."""
    if not hasattr(config, "workerinput"):
        from drill_env.session import DrillingTask

        DrillingTask(seed=0).step(1)
        if _warm_up is not None:
            _warm_up.wait()


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The tests marked ``slow`` first, the rest after in their collected order.

    pytest-xdist hands the workers one test at a time (``--maxschedchunk=1`` in
    ``pyproject.toml``), so the long tests spread over the workers from the start and the short
    ones fill the end, instead of one worker finishing a long test alone. The slow tests take
    turns by file (the first of each file, then the second of each, ...): the tests of a file that
    share an expensive set-up (``shared``) do not start together, one worker waiting while the
    other builds it. A split test's chunks keep their order in their file, so the test of their
    aggregate, after them, finds their episodes computed."""
    by_file: dict[str, list[pytest.Item]] = {}
    rest = []
    for item in items:
        if item.get_closest_marker("slow") is None:
            rest.append(item)
        else:
            by_file.setdefault(item.nodeid.split("::")[0], []).append(item)
    longest = max(map(len, by_file.values()), default=0)
    turns = [group[turn] for turn in range(longest) for group in by_file.values() if turn < len(group)]
    items[:] = turns + rest


@pytest.fixture(scope="session")
def shared(tmp_path_factory: pytest.TempPathFactory) -> SharedResults:
    """Results computed once for the whole run, by whichever worker asks first (``tests/shared.py``):
    in the run's temporary folder, which pytest-xdist's workers each have a folder under."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    return SharedResults(root / "shared")


@pytest.fixture(scope="session")
def idle_cell() -> DrillingCell:
    """A cell nobody touches (reset it before use)."""
    from drill_env.sim.cell import DrillingCell

    return DrillingCell(None, seed=0)


@pytest.fixture
def pushed_cell() -> DrillingCell:
    from drill_env.sim.cell import DrillingCell
    from drill_env.sim.operator_protocol import ScriptedWrench

    return DrillingCell(ScriptedWrench(np.array([-20.0, 0.0, 0.0, 0.0, 0.0, 0.0])), seed=0)


@pytest.fixture(scope="session")
def postgres_url():
    """A PostgreSQL server for the distributed-study test.

    ``DRILL_ENV_POSTGRES_URL`` (set by ``.ci/run``, which installs and starts Debian's server on
    loopback) names one; otherwise a throw-away server is started from Debian's ``initdb`` in a
    temporary folder. The test skips, saying why, only when neither is possible outside CI.
    """
    import glob
    import shutil
    import socket
    import subprocess
    import tempfile
    from pathlib import Path

    url = os.environ.get("DRILL_ENV_POSTGRES_URL")
    if url:
        yield url
        return
    binaries = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    if not binaries:
        reason = "no PostgreSQL server: set DRILL_ENV_POSTGRES_URL or install Debian's postgresql package"
        if os.environ.get("CI"):
            pytest.fail(reason)
        pytest.skip(reason)
    bin_dir = os.path.dirname(binaries[-1])
    # Not under pytest's temporary folder: that one is private to the user running the tests.
    folder = Path(tempfile.mkdtemp(prefix="drill_env_postgres_"))
    data = folder / "data"
    run_as: list[str] = []
    if os.geteuid() == 0:  # the server refuses to run as root: as Debian's postgres user
        shutil.chown(folder, "postgres")
        run_as = ["runuser", "-u", "postgres", "--"]
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    subprocess.run(
        [*run_as, f"{bin_dir}/initdb", "-D", str(data), "-A", "trust", "-U", "postgres"],
        check=True,
        capture_output=True,
    )
    options = f"-p {port} -k {folder} -c listen_addresses=127.0.0.1"
    # The server's output goes to its log file: a pipe held open by the server would never end.
    start = [
        f"{bin_dir}/pg_ctl",
        "-D",
        str(data),
        "-l",
        str(folder / "server.log"),
        "-o",
        options,
        "-w",
        "start",
    ]
    subprocess.run([*run_as, *start], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        yield f"postgresql+psycopg://postgres@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run(
            [*run_as, f"{bin_dir}/pg_ctl", "-D", str(data), "-m", "fast", "stop"], capture_output=True
        )
