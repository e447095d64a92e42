"""Argument checks shared by every part of the package (one validator per kind of argument).

Each check returns the value in its canonical type or raises ``ValueError`` with a message that
names the argument, its allowed range and the value received, e.g. ``seed must be an integer >= 0,
got -1``.  Booleans are not accepted as integers (``True`` is an ``int`` in Python, never a count).
Like :mod:`scipy.stats.qmc`, which validates every seed in one place, the seed of a mask, a point
set, a light set or a procedural map is checked by :func:`check_seed`.
"""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_int", "check_number", "check_seed", "check_points"]


def _range_text(low, high, open_low: bool = False, open_high: bool = False) -> str:
    """``in [low, high]``, ``>= low``, ``< high``, ... (empty without bounds)."""
    def g(v):
        return f"{v:g}" if isinstance(v, float) else str(v)
    if low is not None and high is not None:
        return f"in {'(' if open_low else '['}{g(low)}, {g(high)}{')' if open_high else ']'}"
    if low is not None:
        return f"{'>' if open_low else '>='} {g(low)}"
    if high is not None:
        return f"{'<' if open_high else '<='} {g(high)}"
    return ""


def check_int(value, name: str, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as a Python ``int`` (numpy integers allowed, booleans not) in ``[minimum, maximum]``.

    Messages: ``"{name} must be an integer >= {minimum}, got {value!r}"`` (or ``"... in [minimum,
    maximum]"`` when both bounds are given).
    """
    what = _range_text(minimum, maximum)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer{' ' + what if what else ''}, got {value!r}")
    v = int(value)
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise ValueError(f"{name} must be an integer {what}, got {value!r}")
    return v


def check_number(value, name: str, low: float | None = None, high: float | None = None, *,
                 open_low: bool = False, open_high: bool = False) -> float:
    """``value`` as a finite ``float`` in the range ``low .. high`` (either end optional, open or closed).

    Message: ``"{name} must be a finite number {range}, got {value!r}"``, the range written as
    ``> 0``, ``>= 0``, ``in [1, 100]``, ``in (0, 0.5)``, ...
    """
    what = _range_text(low, high, open_low, open_high)
    msg = f"{name} must be a finite number{' ' + what if what else ''}, got {value!r}"
    if isinstance(value, (bool, np.bool_, str, bytes)):  # "1" is not a number here, as seeds are not
        raise ValueError(msg)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(msg) from None
    if not (np.isfinite(v) and (low is None or (v > low if open_low else v >= low))
            and (high is None or (v < high if open_high else v <= high))):
        raise ValueError(msg)
    return v


def check_seed(seed, name: str = "seed") -> int:
    """A seed: an integer >= 0 (``seed must be an integer >= 0, got ...``)."""
    return check_int(seed, name, minimum=0)


def check_points(points, name: str = "points", *, torus: bool = True) -> np.ndarray:
    """A point set as a float64 ``(n, 2)`` array of finite values, in ``[0, 1)^2`` when ``torus``."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name} must be an (n, 2) array, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite (no NaN or infinity)")
    if torus and p.size and (p.min() < 0 or p.max() >= 1):
        raise ValueError(f"{name} must lie in [0, 1)^2, got values in [{p.min()}, {p.max()}]")
    return p


def arg_int(minimum: int | None = None, maximum: int | None = None):
    """An ``argparse`` ``type``: an integer in ``[minimum, maximum]``, else argparse's one-line error
    naming the option (``argument --spp: must be an integer >= 1, got 0``)."""
    import argparse

    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
        try:
            return check_int(value, "", minimum, maximum)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc).strip()) from None
    return parse


def arg_int_list(minimum: int | None = None, maximum: int | None = None):
    """An ``argparse`` ``type``: comma-separated integers, each in ``[minimum, maximum]`` (a list)."""
    import argparse
    one = arg_int(minimum, maximum)

    def parse(text):
        parts = [p for p in str(text).split(",") if p.strip()]
        if not parts:
            raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
        return [one(p.strip()) for p in parts]
    return parse
