"""What a results folder records so that its run can be reproduced: the command, its resolved
arguments (``args.yml``, as rl-baselines3-zoo writes them), the package's version and the git
commit it ran at (``run.yml``)."""

from __future__ import annotations

import argparse
import platform
import shlex
import subprocess
from importlib import metadata
from pathlib import Path

import yaml

ENV_ID = "drill_env/CurvedSurfaceDrilling-v2"
"""The environment: the person who answers the controller (``drill_env.human``, docs/human.md)
and the robot's elastic joints (``drill_env.sim.elasticity``). Kept here, at the bottom of the
package, because every run records it (``run.yml``)."""
ENV_ID_V1 = "drill_env/CurvedSurfaceDrilling-v1"
"""The environment before it: the same person, rigid joints."""
ENV_ID_V0 = "drill_env/CurvedSurfaceDrilling-v0"
"""The first environment: the fixed-pace person and rigid joints, with whom the results marked v0
were made."""

PACKAGE_ROOT = Path(__file__).resolve().parent.parent


def _plain(value: object) -> object:
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    return value


def git_commit(paths: tuple[str, ...] = (), untracked: bool = False) -> dict[str, object]:
    """The commit the code ran at and whether the tree had changes; ``None`` outside git.
    ``paths``: only changes below them count (default: the whole tree); ``untracked``: a file git
    does not track counts as a change too (a new module not yet committed)."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=PACKAGE_ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
        status = subprocess.run(
            ["git", "status", "--porcelain", *([] if untracked else ["--untracked-files=no"]), "--", *paths],
            cwd=PACKAGE_ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "uncommitted_changes": None}
    return {"commit": commit, "uncommitted_changes": bool(status.strip())}


def write_run_info(out: Path, command: str, arguments: argparse.Namespace | dict, argv: list[str]) -> None:
    """Write ``command.txt`` (the command as typed), ``args.yml`` (every argument, resolved,
    defaults included) and ``run.yml`` (version, commit, Python and library versions) into
    ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    values = vars(arguments) if isinstance(arguments, argparse.Namespace) else dict(arguments)
    # Quoted as a shell needs it, so that the line can be pasted back (an argument with a space).
    (out / "command.txt").write_text(" ".join(["python -m", command, shlex.join(argv)]).strip() + "\n")
    resolved = {key: _plain(value) for key, value in sorted(values.items())}
    (out / "args.yml").write_text(yaml.safe_dump(resolved, sort_keys=True))
    versions = {}
    for package in ("drill_env", "mujoco", "numpy", "scipy", "numba", "gymnasium"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    info = {
        "command": command,
        "env_id": ENV_ID,
        **git_commit(),
        "python": platform.python_version(),
        "versions": versions,
    }
    (out / "run.yml").write_text(yaml.safe_dump(info, sort_keys=True))
