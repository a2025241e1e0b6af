"""Argument checks shared by the package: refuse a bad value where it is given, naming it.

Every ``check_*`` function takes the name the user typed (a keyword argument, or a field of a
configuration dataclass) and the value, and returns the value in its plain type (a float, an int,
a bool, an array) or raises: ``TypeError`` for a value of the wrong type, ``ValueError`` for one
out of range, not finite, or not among the choices. Every message reads
``"<name> must be <what is valid>, got <value>"``, e.g. ``"guidance must be a bool, got 'maybe'"``.

Numbers are ints and floats, Python's or numpy's (and numeric 0-d arrays), never bools or
strings; NaN is always refused, infinity unless ``allow_inf`` (a limit that ``inf`` switches off).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping

import numpy as np

from drill_env.errors import BadTypeError, BadValueError


def shown(value: object) -> str:
    """``repr(value)`` on one line, cut short if long (for messages)."""
    text = " ".join(repr(value).split())
    return text if len(text) <= 120 else text[:117] + "..."


def _article(noun: str) -> str:
    return f"an {noun}" if noun[:1].lower() in "aeiou" else f"a {noun}"


def is_number(value: object) -> bool:
    """An int or float (Python's or numpy's, or a numeric 0-d array), not a bool."""
    if isinstance(value, bool | np.bool_):
        return False
    if isinstance(value, int | float | np.integer | np.floating):
        return True
    return isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf"


def _bounds_text(low, high, above, below) -> str:
    """The bounds in words: positive, non-negative, in [0, 90), >= 1, ... (empty for none)."""
    if above == 0 and low is None and high is None and below is None:
        return "positive"
    if low == 0 and above is None and high is None and below is None:
        return "non-negative"
    left = f"[{low:g}" if low is not None else (f"({above:g}" if above is not None else None)
    right = f"{high:g}]" if high is not None else (f"{below:g})" if below is not None else None)
    if left is not None and right is not None:
        return f"in {left}, {right}"
    if left is not None:
        return f">= {low:g}" if low is not None else f"> {above:g}"
    if right is not None:
        return f"<= {high:g}" if high is not None else f"< {below:g}"
    return ""


def _within(x: float, low, high, above, below) -> bool:
    return (
        (low is None or x >= low)
        and (high is None or x <= high)
        and (above is None or x > above)
        and (below is None or x < below)
    )


_SMALL = 64
"""Arrays up to this size take :func:`check_array`'s fast path."""


_FLOAT64 = np.dtype(np.float64)


def _all_within(values: list[float], low, high, above, below) -> bool:
    """Every value finite (NaN fails every comparison) and within the bounds."""
    if not all(-math.inf < x < math.inf for x in values):
        return False
    if low is None and high is None and above is None and below is None:
        return True
    return all(_within(x, low, high, above, below) for x in values)


def check_number(
    name: str,
    value: object,
    *,
    low: float | None = None,
    high: float | None = None,
    above: float | None = None,
    below: float | None = None,
    positive: bool = False,
    allow_inf: bool = False,
) -> float:
    """``value`` as a float: a number, not NaN, finite unless ``allow_inf``, within
    ``[low, high]`` and ``(above, below)`` (each bound optional); ``positive`` is ``above=0``."""
    if positive:
        above = 0.0 if above is None else max(above, 0.0)
    number = is_number(value)
    if number:
        try:
            x = float(value)
        except OverflowError:  # a Python int beyond a float's range
            x = math.copysign(math.inf, int(value))
        if not math.isnan(x) and (allow_inf or not math.isinf(x)) and _within(x, low, high, above, below):
            return x
    bounds = _bounds_text(low, high, above, below)
    kind = "number (or inf)" if allow_inf else "finite number"
    wanted = _article(f"{bounds} {kind}" if bounds in ("positive", "non-negative") else kind)
    if bounds and bounds not in ("positive", "non-negative"):
        wanted = f"{wanted} {bounds}"
    error = BadValueError if number else BadTypeError
    raise error(f"{name} must be {wanted}, got {shown(value)}")


def check_integer(name: str, value: object, *, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int: a Python or numpy integer (not a bool, not a float), in ``[low, high]``."""
    bounds = _bounds_text(low, high, None, None)
    wanted = _article(f"{bounds} integer" if bounds == "non-negative" else "integer")
    if bounds and bounds != "non-negative":
        wanted = f"{wanted} {bounds}"
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise BadTypeError(f"{name} must be {wanted}, got {shown(value)}")
    if not _within(int(value), low, high, None, None):
        raise BadValueError(f"{name} must be {wanted}, got {shown(value)}")
    return int(value)


def check_seed(name: str, value: object, *, optional: bool = True) -> int | None:
    """A seed: a non-negative integer (Python's or numpy's, not a bool; numpy refuses negative
    seeds), or ``None`` if ``optional``."""
    if value is None and optional:
        return None
    wanted = "None or a non-negative integer" if optional else "a non-negative integer"
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise BadTypeError(f"{name} must be {wanted}, got {shown(value)}")
    if value < 0:
        raise BadValueError(f"{name} must be {wanted}, got {shown(value)}")
    return int(value)


def check_bool(name: str, value: object) -> bool:
    """A ``bool`` or ``numpy.bool_`` (not 0/1, not a string), as a bool."""
    if not isinstance(value, bool | np.bool_):
        raise BadTypeError(f"{name} must be a bool, got {shown(value)}")
    return bool(value)


def check_choice(name: str, value: object, choices: Collection[str], *, optional: bool = False) -> str | None:
    """One of the names in ``choices`` (or ``None`` if ``optional``)."""
    if value is None and optional:
        return None
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(choice) for choice in choices)
        alternatives = f"one of {listed}" + (" or None" if optional else "")
        raise BadValueError(f"{name} must be {alternatives}, got {shown(value)}")
    return value


def check_instance(
    name: str, value: object, types: type | tuple[type, ...], *, optional: bool = False, what: str = ""
):
    """An instance of ``types`` (or ``None`` if ``optional``); ``what`` describes them in the
    message (default: their class names)."""
    if value is None and optional:
        return None
    if not isinstance(value, types):
        classes = types if isinstance(types, tuple) else (types,)
        wanted = what or " or ".join(_article(cls.__name__) for cls in classes)
        wanted += " or None" if optional else ""
        raise BadTypeError(f"{name} must be {wanted}, got {type(value).__name__} {shown(value)}")
    return value


def check_array(
    name: str,
    value: object,
    shape: tuple[int, ...],
    *,
    low: float | None = None,
    high: float | None = None,
    above: float | None = None,
    below: float | None = None,
    positive: bool = False,
) -> np.ndarray:
    """``value`` as a new float array of ``shape`` (-1: any length) of finite numbers within the
    bounds (as :func:`check_number`'s). Sequences and numpy arrays of ints or floats only: not
    bools, not strings."""
    if positive:
        above = 0.0 if above is None else max(above, 0.0)

    def refuse(error: type[Exception], detail: str = "") -> Exception:
        bounds = _bounds_text(low, high, above, below)
        numbers = "finite numbers"
        if bounds in ("positive", "non-negative"):
            numbers = f"{bounds} finite numbers"
        elif bounds:
            numbers = f"finite numbers {bounds}"
        if len(shape) == 1 and shape[0] >= 0:
            wanted = f"{shape[0]} {numbers}"
        else:
            dims = ", ".join("n" if size < 0 else str(size) for size in shape)
            wanted = f"an array ({dims}) of {numbers}"
        return error(f"{name} must be {wanted}, got {detail}{shown(value)}")

    if (
        type(value) is np.ndarray
        and value.dtype is _FLOAT64
        and value.shape == shape
        and value.size <= _SMALL
        and _all_within(value.ravel().tolist(), low, high, above, below)
    ):
        # The common case, a small float array of the right shape, checked on plain floats
        # (the tick's inputs are checked so every operator period: numpy's calls cost more
        # than the check).
        return value.copy()
    if isinstance(value, str | bytes | Mapping):
        raise refuse(BadTypeError)
    try:
        array = np.array(value)
    except (ValueError, TypeError) as error:  # ragged sequences
        raise refuse(BadValueError) from error
    if array.dtype.kind not in "iuf":
        raise refuse(BadTypeError)
    if array.ndim != len(shape) or any(
        want >= 0 and got != want for got, want in zip(array.shape, shape, strict=True)
    ):
        raise refuse(BadValueError, f"shape {array.shape}: ")
    array = array.astype(float)
    if not np.all(np.isfinite(array)):
        raise refuse(BadValueError)
    if any(bound is not None for bound in (low, high, above, below)) and not all(
        _within(x, low, high, above, below) for x in array.flat
    ):
        raise refuse(BadValueError)
    return array


def check_keys(name: str, mapping: Mapping, known: Collection[str]) -> Mapping:
    """``mapping``, every key of which is one of ``known``; the unknown ones are named."""
    unknown = [key for key in mapping if key not in known]
    if unknown:
        listed = ", ".join(repr(key) for key in unknown)
        raise BadValueError(f"{name} has unknown keys {listed}; the keys are {', '.join(known)}")
    return mapping


def check_angles(name: str, value: object) -> tuple[tuple[float, float], ...]:
    """Drilling angles of targets: a non-empty sequence of (phi, theta) pairs in degrees, phi in
    [0, 90) (the axis out of the surface), theta finite."""
    rows = check_array(name, value, (-1, 2))
    if rows.shape[0] == 0:
        raise BadValueError(f"{name} must hold at least one (phi, theta) pair, got {shown(value)}")
    for i, (phi, _) in enumerate(rows):
        check_number(f"{name}[{i}] phi (degrees)", float(phi), low=0.0, below=90.0)
    return tuple((float(phi), float(theta)) for phi, theta in rows)


def check_locations(
    name: str, value: object, count: int, half_extent: tuple[float, float]
) -> tuple[tuple[float, float], ...]:
    """Places of ``count`` targets: (x, y) pairs in the workpiece frame [m], each on the
    workpiece's footprint ``|x| <= half_extent[0]``, ``|y| <= half_extent[1]``."""
    rows = check_array(f"{name} (x, y) [m]", value, (-1, 2))
    if len(rows) != count:
        raise BadValueError(f"{name} must hold one (x, y) per target: {count} angles, {len(rows)} locations")
    half_x, half_y = half_extent
    for i, (x, y) in enumerate(rows):
        if abs(x) > half_x or abs(y) > half_y:
            raise BadValueError(
                f"{name}[{i}] (x={x:g}, y={y:g}) lies off the workpiece, whose footprint is "
                f"|x| <= {half_x:.3f} m, |y| <= {half_y:.3f} m"
            )
    return tuple((float(x), float(y)) for x, y in rows)


def require(config: object, names: tuple[str, ...], *, positive: bool = False, what: str = "") -> None:
    """Each named field of ``config`` must be a finite number, > 0 if ``positive`` else >= 0
    (:func:`check_number`, the field named, after ``what`` if given)."""
    for name in names:
        label = f"{what} {name}".strip()
        if positive:
            check_number(label, getattr(config, name), positive=True)
        else:
            check_number(label, getattr(config, name), low=0.0)
