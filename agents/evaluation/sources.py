"""The policies of an evaluation, as the episodes' jobs take them: each spec loaded once (a bad
spec or file is refused before anything runs), labelled, with the env keywords it brings and a
fingerprint of its files, so that a stored episode is reused only for the same policy."""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path

import yaml

from agents.evaluation.jobs import PolicySource
from agents.policies.loading import GUARDED_PREFIX, load_policy, split_guarded
from drill_env.errors import BadValueError

POLICY_ENV_KEYWORDS = ("policy_hz", "control_mass", "stability_guard")
"""The env keywords a policy brings: what its actions mean, how often it acts, and whether the
stability guard wraps it (a ``guarded:`` spec). Everything else
about the env (guidance, operators, targets, time limit, reward weights) is the evaluation's, the
same for every policy."""


def _file_hash(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()[:16]


def policy_files(spec: str) -> list[Path]:
    """The files a spec's policy is read from (its fingerprint's part besides the spec)."""
    kind, _, path = split_guarded(spec)[1].partition(":")
    if kind not in ("tuned", "ppo", "sac") or not path:
        return []
    file = Path(path)
    files = [file]
    if kind in ("ppo", "sac"):
        # The normalisation statistics load_policy reads: vecnormalize.pkl beside the model, or
        # a checkpoint's rl_model_vecnormalize_<n>_steps.pkl.
        checkpoint = re.fullmatch(r"(.+)_(\d+)_steps\.zip", file.name)
        if checkpoint:
            files.append(
                file.with_name(f"{checkpoint.group(1)}_vecnormalize_{checkpoint.group(2)}_steps.pkl")
            )
        files.append(file.with_name("vecnormalize.pkl"))
    return [f for f in files if f.is_file()]


def recorded_env_kwargs(model_file: Path) -> dict:
    """The env keywords a training run recorded beside its model (``config.yml``, else
    ``args.yml``, as ``agents.train`` writes them), for a policy that does not carry them."""
    for name in ("config.yml", "args.yml"):
        path = model_file.with_name(name)
        if not path.is_file():
            continue
        try:
            document = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError):
            continue
        recorded = document.get("env_kwargs") if isinstance(document, dict) else None
        if isinstance(recorded, list):  # "key=value" pairs, as the command line took them
            pairs = (item.partition("=") for item in recorded if isinstance(item, str))
            recorded = {key.strip(): yaml.safe_load(value) for key, _, value in pairs}
        if isinstance(recorded, dict):
            return recorded
    return {}


def policy_env_kwargs(policy, spec: str) -> dict:
    """The env keywords ``policy`` needs (``POLICY_ENV_KEYWORDS`` of its ``env_kwargs``, or of
    its training record for a learned one without them); a ``guarded:`` spec's are its policy's
    with ``stability_guard=True``."""
    guarded, inner = split_guarded(spec)
    if guarded:
        return {**policy_env_kwargs(policy.policy, inner), "stability_guard": True}
    given = getattr(policy, "env_kwargs", None)
    if given is None:
        kind, _, path = spec.partition(":")
        given = recorded_env_kwargs(Path(path)) if kind in ("ppo", "sac") else {}
    return {key: given[key] for key in POLICY_ENV_KEYWORDS if key in given}


def _default_label(spec: str) -> str:
    if spec.startswith(GUARDED_PREFIX) and spec[len(GUARDED_PREFIX) :]:
        return "guarded-" + _default_label(spec[len(GUARDED_PREFIX) :])
    kind, _, path = spec.partition(":")
    return kind if path else spec


def _safe(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", label)


def resolve_policies(texts: list[str]) -> list[PolicySource]:
    """Each ``[LABEL=]SPEC`` as a ``PolicySource``, its policy loaded once here so that a bad
    spec or file is refused before anything runs (``BadValueError``, naming it)."""
    named = []
    for text in texts:
        label, sep, spec = text.partition("=")
        if not sep or ":" in label or "/" in label:  # no label: an '=' in a path is the path's
            label, spec = _default_label(text), text
        named.append((label.strip(), spec.strip()))
    counts: dict[str, int] = {}
    for label, _ in named:
        counts[label] = counts.get(label, 0) + 1
    sources = []
    for label, spec in named:
        if counts[label] > 1:  # two tuned schedules: told apart by their files' names
            label = f"{label}-{Path(spec.partition(':')[2]).stem}" if ":" in spec else label
        try:
            policy = load_policy(spec)
        except ImportError as error:
            raise BadValueError(
                f"policy {spec!r} needs a package that is not installed ({error}); "
                "pip install -e '.[learn]' for learned policies"
            ) from error
        env_kwargs = policy_env_kwargs(policy, spec)
        # What a stored episode must have been made with to be reused: the spec, its files'
        # contents, and the env keywords the policy brought.
        hashes = "".join(f" {f.name}:{_file_hash(f)}" for f in policy_files(spec))
        fingerprint = f"{spec}{hashes} {sorted(env_kwargs.items())}"
        sources.append(
            PolicySource(
                label=_safe(label),
                spec=spec,
                factory=functools.partial(load_policy, spec),
                env_kwargs=env_kwargs,
                fingerprint=fingerprint,
            )
        )
    labels = [s.label for s in sources]
    if len(set(labels)) != len(labels):
        raise BadValueError(f"policy labels must differ, got {', '.join(labels)}; name them LABEL=SPEC")
    return sources
