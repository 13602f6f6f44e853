"""Tests of the one-off studies' own arithmetic (comparison/studies/); their runs are documented, not tested."""
from __future__ import annotations

import math

import pytest

from comparison.studies.step_convergence import extrapolate


@pytest.mark.parametrize("a, b, c", [(5.7, 30.0, 0.0), (-2.0, 1.5, 0.0)])
def test_first_order_extrapolation_is_exact_for_a_first_order_error(a, b, c):
    """m(h) = a + b h: the first-order Richardson value 2 m(h/4) - m(h/2) is a exactly and the observed order 1."""
    h = 1 / 500
    v, order = extrapolate(*(a + b * x + c * x**2 for x in (h, h / 2, h / 4)))
    assert v == pytest.approx(a, rel=1e-12, abs=1e-12)
    assert order == pytest.approx(1.0, rel=1e-9)


def test_observed_order_of_a_second_order_error_is_two():
    """m(h) = a + c h^2: observed order 2 (and the first-order value is off by c h^2 / 8, not exact)."""
    h = 1 / 500
    a, c = 5.7, 1e4
    v, order = extrapolate(*(a + c * x**2 for x in (h, h / 2, h / 4)))
    assert order == pytest.approx(2.0, rel=1e-9)
    assert v - a == pytest.approx(-c * (h / 2) ** 2 + 2 * c * (h / 4) ** 2, rel=1e-9)


def test_second_order_extrapolation_is_exact_for_a_second_order_error():
    """m(h) = a + c h^2: the second-order value (4 m(h/4) - m(h/2)) / 3 is a exactly (the implicit plate's)."""
    h = 1 / 500
    a, c = 5.7, 1e4
    v, _ = extrapolate(*(a + c * x**2 for x in (h, h / 2, h / 4)), p=2)
    assert v == pytest.approx(a, rel=1e-12)


def test_no_order_when_the_differences_change_sign():
    assert math.isnan(extrapolate(1.0, 2.0, 1.5)[1])
