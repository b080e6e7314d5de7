"""Exceptions shared by the whole package.

Every error a user can cause derives from :class:`LocopowerError` (itself a ``ValueError``), so
the CLI can print its message without a traceback. Messages name the bad value, the expected
range and the fix.
"""

from __future__ import annotations


class LocopowerError(ValueError):
    """Base class of every user-facing error in locopower."""


class OutOfValidityRangeError(LocopowerError):
    """A model was evaluated outside the range its data supports.

    Pass ``extrapolate=True`` to the model call (``--extrapolate`` on the CLI) to evaluate anyway.
    """


class DataError(LocopowerError):
    """Input data is missing columns, malformed, or cannot support the requested fit."""


class ConfigError(LocopowerError):
    """A configuration value, scenario file or command-line option is invalid."""


class NotFittedError(LocopowerError):
    """A model's ``predict``-style method was called before ``fit``."""


def check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    unit: str = "",
    fix: str = "",
    error: type[LocopowerError] = ConfigError,
) -> float:
    """Return ``value`` if ``low <= value <= high``; otherwise raise ``error`` naming all three.

    Parameters
    ----------
    name
        Parameter name as the user knows it (e.g. ``"speed_mps"``).
    value, low, high
        The value and its inclusive bounds.
    unit
        Unit appended to the numbers in the message.
    fix
        One sentence telling the user how to fix it.
    """
    u = f" {unit}" if unit else ""
    v = float(value)
    if not (low <= v <= high):  # also catches NaN
        msg = f"{name}={v:g}{u} is outside the expected range [{low:g}, {high:g}]{u}."
        if fix:
            msg += f" {fix}"
        raise error(msg)
    return v


def yaml_error_line(exc: Exception) -> str:
    """One line from a PyYAML error (``yaml.YAMLError``): what went wrong and where (1-based line
    and column), instead of PyYAML's multi-line report with the offending source lines."""
    problem = getattr(exc, "problem", None)
    mark = getattr(exc, "problem_mark", None)
    if problem is None:
        return " ".join(str(exc).split())
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    context = getattr(exc, "context", None)
    return f"{problem}{where}" + (f" ({context})" if context else "") + "; fix the syntax there."
