"""Strict reading of YAML scenario mappings: typed keys, numbers with ``pi``, clear errors.

Every error names the scenario file, the key path (``samples.frequencies_hz[2]``), the bad
value, what was expected and how to fix it. Unknown keys are errors (with a "did you mean").

Numbers may be written as YAML numbers or as short arithmetic strings over ``pi`` and ``inf``
(``"pi/32"``, ``"-4*pi/16"``, ``"inf"``); value lists may be a YAML list or
``{linspace: [start, stop, count]}``.
"""

from __future__ import annotations

import ast
import difflib
import math
import operator
from collections.abc import Sequence
from typing import Any

import numpy as np

from locopower.errors import ConfigError

_OPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_NAMES = {"pi": math.pi, "inf": math.inf}


def _eval_expr(node: ast.AST) -> float:
    if isinstance(node, ast.Expression):
        return _eval_expr(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        v = _eval_expr(node.operand)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_eval_expr(node.left), _eval_expr(node.right))
    raise ValueError("unsupported expression")


class Node:
    """A mapping from a scenario file with its key path, for typed, checked access.

    Parameters
    ----------
    data
        The parsed YAML mapping.
    path
        Key path of this mapping (``""`` for the document root).
    source
        File name or scenario name, used in messages.
    """

    def __init__(self, data: Any, path: str, source: str) -> None:
        self.path = path
        self.source = source
        if not isinstance(data, dict):
            raise self.error(
                f"{self.where()} must be a mapping of keys to values, got "
                f"{type(data).__name__} {data!r}",
                "write it as 'key: value' lines",
            )
        self.data: dict[str, Any] = data
        self._used: set[str] = set()

    # --- messages ------------------------------------------------------------------------------
    def key_path(self, key: str | int) -> str:
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        return f"{self.path}.{key}" if self.path else key

    def where(self, key: str | int | None = None) -> str:
        p = self.path if key is None else self.key_path(key)
        return f"'{p}'" if p else "the document"

    def error(self, what: str, fix: str = "") -> ConfigError:
        msg = f"scenario {self.source}: {what}."
        if fix:
            msg += f" Fix: {fix}."
        return ConfigError(msg)

    # --- access --------------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def raw(self, key: str, default: Any = ..., *, fix: str = "") -> Any:
        self._used.add(key)
        if key not in self.data or self.data[key] is None:
            if default is ...:
                raise self.error(
                    f"missing required key {self.where(key)}", fix or f"add '{key}:' to it"
                )
            return default
        return self.data[key]

    def node(self, key: str, default: Any = ...) -> Node | None:
        v = self.raw(key, default)
        if v is None:
            return None
        return Node({} if v is default else v, self.key_path(key), self.source)

    def string(self, key: str, default: Any = ..., choices: Sequence[str] | None = None) -> str:
        v = self.raw(key, default)
        if v is None:
            return v
        if not isinstance(v, str):
            raise self.error(
                f"{self.where(key)}={v!r} must be a text string", f"write e.g. {key}: name"
            )
        if choices is not None and v not in choices:
            close = difflib.get_close_matches(v, list(choices), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise self.error(
                f"{self.where(key)}={v!r} is not one of {', '.join(choices)}{hint}",
                f"use one of {', '.join(choices)}",
            )
        return v

    def boolean(self, key: str, default: Any = ...) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise self.error(f"{self.where(key)}={v!r} must be true or false")
        return v

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        low: float = -math.inf,
        high: float = math.inf,
        low_open: bool = False,
        unit: str = "",
        integer: bool = False,
    ) -> float:
        v = self.raw(key, default)
        if v is None:
            return v
        return check_number(
            v, self.key_path(key), self.source, low=low, high=high, low_open=low_open,
            unit=unit, integer=integer,
        )  # fmt: skip

    def numbers(
        self,
        key: str,
        default: Any = ...,
        *,
        length: int | None = None,
        min_length: int = 1,
        low: float = -math.inf,
        high: float = math.inf,
        unit: str = "",
    ) -> list[float]:
        v = self.raw(key, default)
        if v is None:
            return v
        return check_numbers(
            v, self.key_path(key), self.source, length=length, min_length=min_length,
            low=low, high=high, unit=unit,
        )  # fmt: skip

    def finish(self) -> None:
        """Raise for keys this mapping has that nobody read (typos, unsupported settings)."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            k = unknown[0]
            close = difflib.get_close_matches(str(k), sorted(self._used), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            known = ", ".join(sorted(self._used)) or "none"
            raise self.error(
                f"unknown key {self.where(str(k))}{hint}",
                f"remove it or use one of the keys this section accepts: {known}",
            )


def _err(source: str, what: str, fix: str = "") -> ConfigError:
    msg = f"scenario {source}: {what}."
    if fix:
        msg += f" Fix: {fix}."
    return ConfigError(msg)


def parse_number(v: Any, path: str, source: str) -> float:
    """A YAML number or an arithmetic string over ``pi``/``inf`` as a float."""
    if isinstance(v, bool):
        raise _err(source, f"'{path}'={v!r} must be a number, not true/false")
    if isinstance(v, int) and len(str(abs(v))) > 308:  # would overflow a float
        digits = len(str(abs(v)))
        raise _err(source, f"'{path}' is a {digits}-digit integer, far too large", "give a number")
    if isinstance(v, int | float):
        return float(v)
    if isinstance(v, str):
        try:
            return float(_eval_expr(ast.parse(v.strip(), mode="eval")))
        except (SyntaxError, ValueError, ZeroDivisionError, TypeError, OverflowError):
            pass
    raise _err(
        source,
        f"'{path}'={v!r} is not a number",
        "write a number, or a short expression such as 'pi/32' or '-4*pi/16'",
    )


#: Cap on the values of a ``{linspace: [a, b, n]}`` list.
MAX_LINSPACE_COUNT = 10_000


def check_number(
    v: Any,
    path: str,
    source: str,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    unit: str = "",
    integer: bool = False,
) -> float:
    x = parse_number(v, path, source)
    u = f" {unit}" if unit else ""
    if math.isnan(x) or x > high or x < low or (low_open and x <= low):
        lo = "(" if low_open else "["
        raise _err(
            source,
            f"'{path}'={x:g}{u} is outside the allowed range {lo}{low:g}, {high:g}]{u}",
            "choose a value inside that range",
        )
    if integer and not float(x).is_integer():
        raise _err(source, f"'{path}'={x:g} must be a whole number")
    return x


def check_numbers(
    v: Any,
    path: str,
    source: str,
    *,
    length: int | None = None,
    min_length: int = 1,
    low: float = -math.inf,
    high: float = math.inf,
    unit: str = "",
) -> list[float]:
    if isinstance(v, dict):
        if set(v) != {"linspace"}:
            raise _err(
                source,
                f"'{path}' is a mapping {v!r}; a value list is a list or {{linspace: [a, b, n]}}",
                "write e.g. [0.5, 0.8, 1.1] or {linspace: [-1, 1, 7]}",
            )
        lin = check_numbers(v["linspace"], f"{path}.linspace", source, length=3)
        if lin[2] < 1 or not lin[2].is_integer():
            raise _err(source, f"'{path}.linspace' count={lin[2]:g} must be a whole number >= 1")
        if lin[2] > MAX_LINSPACE_COUNT:
            raise _err(
                source,
                f"'{path}.linspace' count={lin[2]:g} is above the cap of {MAX_LINSPACE_COUNT}",
                "use fewer values (each is a control the planner tries at every expansion)",
            )
        values = [float(x) for x in np.linspace(lin[0], lin[1], int(lin[2]))]
        for i, x in enumerate(values):
            check_number(x, f"{path}[{i}]", source, low=low, high=high, unit=unit)
        return values
    if not isinstance(v, list | tuple):
        raise _err(source, f"'{path}'={v!r} must be a list of numbers", "write e.g. [1.0, 2.0]")
    if length is not None and len(v) != length:
        raise _err(
            source, f"'{path}' has {len(v)} values; expected {length}", f"give {length} numbers"
        )
    if len(v) < min_length:
        raise _err(source, f"'{path}' needs at least {min_length} value(s); got {len(v)}")
    return [
        check_number(x, f"{path}[{i}]", source, low=low, high=high, unit=unit)
        for i, x in enumerate(v)
    ]
