"""A exp(-B x) + C least squares: exact recovery, constant choice, straight points, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from locopower.errors import DataError
from locopower.xrl.curvefit import fit_exp_curve

X = np.array([1.2, 1.5, 2.1, 5.2, 8.6, 11.8, 14.7])


@pytest.mark.parametrize(
    ("a", "b", "c"),
    [(240.6, 1.26, 88.82), (-1.4, 0.07, -4.35), (9.21, 0.34, -6.12), (13.92, 5.78, 0.764)],
)
def test_noise_free_exact(a, b, c):
    x = X if b < 5 else np.array([0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6])
    fit = fit_exp_curve(x, a * np.exp(-b * x) + c)
    assert fit.form == "exp"
    np.testing.assert_allclose([fit.curve.A, fit.curve.B, fit.curve.C], [a, b, c], rtol=1e-6)


def test_straight_points_pin_the_limit():
    x = np.append(X[:4], np.inf)
    fit = fit_exp_curve(x, 9.21 * np.exp(-0.34 * x) - 6.12)
    np.testing.assert_allclose(
        [fit.curve.A, fit.curve.B, fit.curve.C], [9.21, 0.34, -6.12], rtol=1e-6
    )


def test_constant_chosen_when_no_trend():
    rng = np.random.default_rng(4)
    assert fit_exp_curve(X, np.full(7, 106.9)).form == "constant"
    fit = fit_exp_curve(X, 106.9 + rng.normal(0, 1, 7))
    assert fit.form == "constant" and fit.p_value > 0.05
    assert fit.curve.C == pytest.approx(np.mean(fit.curve(X)))
    assert fit_exp_curve(X, 106.9 + rng.normal(0, 1, 7), form="exp").form == "exp"


def test_refusals():
    with pytest.raises(DataError, match="at least 3 distinct turn_radius_m values, got 2"):
        fit_exp_curve([1, 1, 2], [3, 3, 4], x_name="turn_radius_m")
    with pytest.raises(DataError, match="finite"):
        fit_exp_curve([1, 2, 3], [1, np.nan, 2])
    with pytest.raises(DataError, match="form="):
        fit_exp_curve([1, 2, 3], [1, 2, 3], form="cubic")
