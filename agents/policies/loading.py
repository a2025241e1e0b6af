"""``load_policy``: any damping policy of the project from a short spec.

| spec | policy |
|---|---|
| ``"baseline"`` | the paper's Table I schedule (``agents.policies.paper.PaperSchedule``) |
| ``"tuned:PATH"`` | a schedule of the family of ``agents.policies.tuned``, from its JSON file |
| ``"ppo:PATH"`` | a stable-baselines3 PPO model zip (with ``vecnormalize.pkl`` beside it, if saved) |
| ``"sac:PATH"`` | a stable-baselines3 SAC model zip (same) |
| ``"guarded:SPEC"`` | the policy of ``SPEC`` run with the env's stability guard (``stability_guard=True``) |

Every policy has stable-baselines3's ``predict(obs, state, episode_start, deterministic)``. A model
written by ``python -m agents.train`` carries what it was trained with (``drill_env_run``: the env
keywords that change what an action or observation means, and the residual action if any), so
that the loaded policy acts in the env's own action space and says in ``env_kwargs`` which env it
needs. Its normalisation is ``vecnormalize.pkl`` beside the zip, or for a checkpoint
``rl_model_<n>_steps.zip`` the ``rl_model_vecnormalize_<n>_steps.pkl`` beside it.
"""

from __future__ import annotations

import inspect
import pickle
import re
from pathlib import Path

import numpy as np

from agents.policies.paper import PaperSchedule
from agents.policies.residual import ResidualPolicy, ResidualSpec
from agents.policies.tuned import TunedSchedule, load_schedules
from drill_env.checks import check_instance, check_keys
from drill_env.errors import BadValueError

POLICY_KINDS = ("baseline", "tuned:PATH", "ppo:PATH", "sac:PATH", "guarded:SPEC")
GUARDED_PREFIX = "guarded:"
"""A spec's prefix that runs its policy with the env's stability guard (``drill_env.sim.guard``)."""


def split_guarded(spec: str) -> tuple[bool, str]:
    """Whether ``spec`` asks for the guard, and the policy's own spec; a bare ``guarded:`` or a
    doubled prefix is refused (``BadValueError``)."""
    if not spec.startswith(GUARDED_PREFIX):
        return False, spec
    inner = spec[len(GUARDED_PREFIX) :].strip()
    if not inner or inner.startswith(GUARDED_PREFIX):
        raise BadValueError(
            f"policy spec {spec!r}: 'guarded:' must be followed by one policy's spec, e.g. "
            "guarded:baseline or guarded:ppo:PATH"
        )
    return True, inner


class GuardedPolicy:
    """A policy run with the env's stability guard: it acts as ``policy`` does; ``env_kwargs``
    (what the evaluation builds its env with) adds ``stability_guard=True`` to the policy's own."""

    def __init__(self, policy) -> None:
        self.policy = policy

    @property
    def env_kwargs(self) -> dict:
        return {**(getattr(self.policy, "env_kwargs", None) or {}), "stability_guard": True}

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.policy.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )


class NormalizedPolicy:
    """A stable-baselines3 model behind the observation normalisation it was trained with;
    ``env_kwargs`` are the env keywords it needs (from its training record)."""

    def __init__(self, model, normalizer, env_kwargs: dict | None = None) -> None:
        self.model = model
        self.normalizer = normalizer
        self.env_kwargs = dict(env_kwargs or {})

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        observation = np.asarray(observation, dtype=np.float32)
        if self.normalizer is not None:
            observation = self.normalizer.normalize_obs(observation)
        return self.model.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )


def load_policy(spec: str, **options):
    """A policy from ``spec`` (see the module docstring); ``options`` go to ``PaperSchedule``."""
    check_instance("spec", spec, str, what=f"a string, one of {', '.join(POLICY_KINDS)}")
    guarded, inner = split_guarded(spec)
    if guarded:
        return GuardedPolicy(load_policy(inner, **options))
    if spec == "baseline":
        keywords = tuple(inspect.signature(PaperSchedule).parameters)
        check_keys("load_policy('baseline') options", options, keywords)
        return PaperSchedule(**options)
    kind, _, path = spec.partition(":")
    if kind not in ("tuned", "ppo", "sac") or not path:
        raise BadValueError(f"unknown policy spec {spec!r}; the kinds are {', '.join(POLICY_KINDS)}")
    if options:
        raise BadValueError(
            f"options {', '.join(map(repr, options))} are PaperSchedule keywords, for spec 'baseline' "
            f"only, not {spec!r}"
        )
    file = Path(path)
    if kind == "tuned":
        with_guidance, without_guidance = load_schedules(file)
        return TunedSchedule(with_guidance, without_guidance=without_guidance)
    if not file.is_file():
        raise BadValueError(
            f"policy file {file} for {spec!r} does not exist or is not a file "
            f"(the kinds are {', '.join(POLICY_KINDS)})"
        )
    # stable-baselines3 (and torch) only when a learned policy is asked for: the schedules load
    # without the "learn" extra, and a worker that plays a schedule does not pay torch's import.
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecNormalize

    algorithm = {"ppo": PPO, "sac": SAC}[kind]
    try:
        model = algorithm.load(file, device="cpu")
    except Exception as error:
        raise BadValueError(
            f"cannot read {file} as a stable-baselines3 {kind.upper()} model: {error}"
        ) from error
    normalizer = None
    statistics = statistics_file(file)
    if statistics is not None:
        try:
            with open(statistics, "rb") as handle:
                normalizer = pickle.load(handle)
        except Exception as error:
            raise BadValueError(f"cannot read the normalisation statistics {statistics}: {error}") from error
        if not isinstance(normalizer, VecNormalize):
            raise BadValueError(f"{statistics} does not hold VecNormalize statistics")
        normalizer.training = False
        normalizer.norm_reward = False
    record = getattr(model, "drill_env_run", None) or {}
    policy = NormalizedPolicy(model, normalizer, record.get("env_kwargs"))
    if record.get("residual") is not None:
        residual = ResidualPolicy(policy, ResidualSpec.from_dict(record["residual"]))
        residual.env_kwargs = policy.env_kwargs
        return residual
    return policy


def statistics_file(model_file: Path) -> Path | None:
    """The ``VecNormalize`` statistics saved with ``model_file``, if any (see the module docstring)."""
    beside = model_file.with_name("vecnormalize.pkl")
    checkpoint = re.fullmatch(r"(.+)_(\d+)_steps\.zip", model_file.name)
    if checkpoint:
        named = model_file.with_name(f"{checkpoint.group(1)}_vecnormalize_{checkpoint.group(2)}_steps.pkl")
        if named.is_file():
            return named
    return beside if beside.is_file() else None
