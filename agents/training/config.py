"""What a training run is configured by: the algorithm's hyperparameters (YAML, as in
rl-baselines3-zoo) and the env's keywords (``--env-kwargs key=value``), checked before anything is
built so that a typo ends the run at once with its name, not an hour in.

A hyperparameter file is one mapping of the algorithm's keywords, plus the zoo's extras:
``policy`` (default ``MlpPolicy``), ``normalize`` (``true``, ``false`` or ``VecNormalize``'s
keywords), ``n_timesteps`` and ``n_envs`` (defaults for ``--timesteps`` and ``--n-envs``).
``policy_kwargs`` is a mapping (never Python code to evaluate); its ``activation_fn`` a name
(``tanh``, ``relu``, ``elu``, ``leaky_relu``). A learning rate or clip range written
``lin_<value>`` falls linearly to 0 over the run, as in the zoo. The defaults live in
``agents/hyperparams/<algo>.yml``; a ``--hyperparams`` file overrides them key by key.
"""

from __future__ import annotations

import copy
import inspect
from collections.abc import Callable
from pathlib import Path

import yaml

from agents.training.envs import ENV_KEYWORDS

HYPERPARAMS_DIR = Path(__file__).resolve().parents[1] / "hyperparams"

EXTRA_KEYS = ("policy", "normalize", "n_timesteps", "n_envs")
"""Keys of a hyperparameter file that are not the algorithm's keywords (the zoo's)."""

ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu")

NORMALIZE_DEFAULTS = {"norm_obs": True, "norm_reward": True}


class UsageError(Exception):
    """A bad flag, file or keyword: reported in one line naming it, exit code 2."""


def algorithms() -> dict[str, type]:
    """The stable-baselines3 algorithms ``--algo`` names (imported on demand: torch is slow to load)."""
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}


ALGORITHM_NAMES = ("ppo", "sac")


def read_yaml_mapping(path: Path, what: str) -> dict:
    """A YAML file that must hold one mapping (an empty file is an empty mapping)."""
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise UsageError(f"cannot read the {what} file {path}: {error.strerror or error}") from error
    try:
        values = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise UsageError(
            f"the {what} file {path} is not valid YAML: {' '.join(str(error).split())}"
        ) from error
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise UsageError(
            f"the {what} file {path} must hold a mapping of names to values, got {type(values).__name__}"
        )
    return values


def load_hyperparams(algo: str, path: Path | None) -> dict:
    """The algorithm's defaults, overridden key by key by ``path``'s, checked against the
    algorithm's keywords."""
    values = read_yaml_mapping(HYPERPARAMS_DIR / f"{algo}.yml", "default hyperparameter")
    if path is not None:
        values = {**values, **read_yaml_mapping(path, "hyperparameter")}
    check_hyperparams(algo, values, path or HYPERPARAMS_DIR / f"{algo}.yml")
    return values


def algorithm_keywords(algo: str) -> tuple[str, ...]:
    parameters = inspect.signature(algorithms()[algo]).parameters
    return tuple(name for name in parameters if name not in ("self", "env", "policy"))


def check_hyperparams(algo: str, values: dict, source: Path) -> None:
    known = algorithm_keywords(algo)
    unknown = [key for key in values if key not in known and key not in EXTRA_KEYS]
    if unknown:
        raise UsageError(
            f"unknown {algo.upper()} hyperparameter {', '.join(map(repr, unknown))} in {source} "
            f"(keywords of stable_baselines3.{algo.upper()}, or {', '.join(EXTRA_KEYS)})"
        )
    normalize = values.get("normalize", True)
    if not isinstance(normalize, bool | dict):
        raise UsageError(
            f"normalize in {source} must be true, false or VecNormalize's keywords, got {normalize!r}"
        )
    policy_kwargs = values.get("policy_kwargs", {})
    if not isinstance(policy_kwargs, dict):
        raise UsageError(f"policy_kwargs in {source} must be a mapping, got {policy_kwargs!r}")
    activation = policy_kwargs.get("activation_fn")
    if activation is not None and activation not in ACTIVATIONS:
        raise UsageError(
            f"policy_kwargs.activation_fn in {source} must be one of {', '.join(ACTIVATIONS)}, "
            f"got {activation!r}"
        )
    for key in ("learning_rate", "clip_range"):
        value = values.get(key)
        if isinstance(value, str):
            _linear_start(key, value, source)


def _linear_start(key: str, value: str, source: Path | str) -> float:
    if not value.startswith("lin_"):
        raise UsageError(f"{key} in {source} must be a number or lin_<number>, got {value!r}")
    try:
        return float(value[len("lin_") :])
    except ValueError as error:
        raise UsageError(f"{key} in {source} must be a number or lin_<number>, got {value!r}") from error


def linear_schedule(start: float) -> Callable[[float], float]:
    """The zoo's ``lin_<value>``: ``start`` at the beginning of the run, 0 at its end."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * start

    return schedule


def algorithm_kwargs(values: dict) -> dict:
    """The keywords for the algorithm's constructor: the extras taken out, schedules and the
    activation function made from their names."""
    import torch.nn as nn

    kwargs = {key: copy.deepcopy(value) for key, value in values.items() if key not in EXTRA_KEYS}
    for key in ("learning_rate", "clip_range"):
        if isinstance(kwargs.get(key), str):
            kwargs[key] = linear_schedule(_linear_start(key, kwargs[key], "the hyperparameters"))
    policy_kwargs = kwargs.get("policy_kwargs")
    if policy_kwargs and "activation_fn" in policy_kwargs:
        names = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU}
        policy_kwargs["activation_fn"] = names[policy_kwargs["activation_fn"]]
    return kwargs


def normalize_kwargs(values: dict) -> dict | None:
    """``VecNormalize``'s keywords, or ``None`` without normalisation; its ``gamma`` is the
    algorithm's, so that the reward is scaled by the return the learner discounts."""
    normalize = values.get("normalize", True)
    if normalize is False:
        return None
    kwargs = dict(NORMALIZE_DEFAULTS)
    if isinstance(normalize, dict):
        kwargs.update(normalize)
    kwargs.setdefault("gamma", values.get("gamma", 0.99))
    return kwargs


def parse_env_kwargs(pairs: list[str] | None) -> dict:
    """``key=value`` pairs, each value read as YAML (``guidance=false``, ``time_limit=60``,
    ``reward_weights={effort: 2}``); a key the env does not take is refused by name."""
    kwargs: dict = {}
    for pair in pairs or []:
        key, sep, text = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise UsageError(f"--env-kwargs takes key=value pairs, got {pair!r}")
        if key not in ENV_KEYWORDS:
            raise UsageError(
                f"unknown env keyword {key!r} in --env-kwargs; the env takes {', '.join(ENV_KEYWORDS)}"
            )
        try:
            kwargs[key] = yaml.safe_load(text)
        except yaml.YAMLError as error:
            raise UsageError(f"--env-kwargs {key}: {text!r} is not a YAML value ({error})") from error
    return kwargs
