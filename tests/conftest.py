"""Shared fixtures: cells are costly to build (scene compile), so tests share them where they can."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering, set before MuJoCo is imported

import numpy as np
import pytest

from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench


@pytest.fixture(scope="session")
def idle_cell() -> DrillingCell:
    """A cell nobody touches (reset it before use)."""
    return DrillingCell(None, seed=0)


@pytest.fixture
def pushed_cell() -> DrillingCell:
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
