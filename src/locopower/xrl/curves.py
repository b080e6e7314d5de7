"""The curve family every XRL model uses: ``y(x) = A exp(-B x) + C``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError


@dataclass(frozen=True)
class ExpCurve:
    """``y(x) = A * exp(-B * x) + C``; with ``A = 0`` (or ``B = 0``) it is a constant.

    Parameters
    ----------
    A, B, C
        Coefficients. ``B`` must be ``>= 0`` so the curve has a finite limit ``C`` as
        ``x -> inf`` (a constant curve has ``A = 0``).
    """

    A: float
    B: float
    C: float

    def __post_init__(self) -> None:
        for name in ("A", "B", "C"):
            if not np.isfinite(getattr(self, name)):
                raise ConfigError(f"ExpCurve.{name}={getattr(self, name)!r} must be finite.")
        if self.B < 0:
            raise ConfigError(f"ExpCurve.B={self.B:g} must be >= 0 so the curve stays bounded.")

    @classmethod
    def constant(cls, value: float) -> ExpCurve:
        """A curve equal to ``value`` everywhere."""
        return cls(0.0, 0.0, float(value))

    @property
    def is_constant(self) -> bool:
        return self.A == 0.0 or self.B == 0.0

    @property
    def limit_at_infinity(self) -> float:
        """``lim_{x -> inf} y(x)``."""
        return self.C if self.B > 0 else self.A + self.C

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Evaluate at ``x`` (any shape; ``inf`` allowed and gives :attr:`limit_at_infinity`)."""
        x = np.asarray(x, dtype=float)
        if self.is_constant:
            return np.full(x.shape, self.A + self.C if self.B == 0 else self.C)
        with np.errstate(over="ignore"):
            return self.A * np.exp(-self.B * x) + self.C

    def inverse(self, y: ArrayLike) -> NDArray[np.float64]:
        """``x`` such that ``y(x) = y``; requires a non-constant curve and ``(y - C) / A > 0``."""
        if self.is_constant:
            raise ConfigError("A constant ExpCurve has no inverse.")
        y = np.asarray(y, dtype=float)
        ratio = (y - self.C) / self.A
        if np.any(ratio <= 0):
            raise ConfigError(
                f"ExpCurve inverse undefined: (y - C)/A must be > 0 (C={self.C:g}, A={self.A:g})."
            )
        return -np.log(ratio) / self.B

    def to_dict(self) -> dict[str, float]:
        return {"A": self.A, "B": self.B, "C": self.C}

    @classmethod
    def from_dict(cls, d: dict[str, float]) -> ExpCurve:
        try:
            return cls(float(d["A"]), float(d["B"]), float(d["C"]))
        except (KeyError, TypeError) as exc:
            raise ConfigError(f"ExpCurve needs keys A, B, C; got {d!r}.") from exc

    def format(self, var: str = "x") -> str:
        """The curve as text in variable ``var``, e.g. ``"13.92*exp(-5.78*t_g) + 0.764"``."""
        if self.is_constant:
            return f"{self.A + self.C if self.B == 0 else self.C:.4g}"
        sign = "-" if self.C < 0 else "+"
        return f"{self.A:.4g}*exp(-{self.B:.4g}*{var}) {sign} {abs(self.C):.4g}"

    def __str__(self) -> str:
        return self.format("x")
