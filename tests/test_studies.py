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


def test_kers_gap_rate_measure_of_a_sine_is_the_closed_form():
    """kers_gap's flip measure: a pitch A sin(2 pi t / T) has mean |rate|^3 = (A w)^3 4 / (3 pi), w = 2 pi / T
    (mean of |cos|^3); central differences on 2000 samples: relative error (w dt)^2 / 2 ~ 5e-6."""
    import numpy as np

    from comparison.studies.kers_gap import part_means, rate_cube_mean

    T, A, n = 0.04, 0.7, 2000
    t = np.arange(n) * T / n
    w = 2 * math.pi / T
    assert rate_cube_mean(A * np.sin(w * t), T / n) == pytest.approx((A * w) ** 3 * 4 / (3 * math.pi), rel=2e-5)
    # tenths of a cycle of sin: their means are (cos(2 pi i/10) - cos(2 pi (i+1)/10)) / (2 pi / 10), to O(1/n)
    edges = np.arange(11) / 10
    want = (np.cos(2 * math.pi * edges[:-1]) - np.cos(2 * math.pi * edges[1:])) / (2 * math.pi / 10)
    assert np.allclose(part_means(np.sin(w * t)), want, atol=2e-3)
    with pytest.raises(ValueError, match="equal parts"):
        part_means(np.zeros(7))


def test_order_study_previous_default_is_the_documented_44_coordinate_field():
    """The order study's 'previous default' row must be the field it names (44 coordinates with the pitch, the
    paper's bending measure), whatever today's default orders are: it is built by replacing fields of
    DEFAULT_ENRICHED, so a field left unpinned follows the default (u chordwise order 5 made it 47 once)."""
    from comparison.studies.enriched_orders import PREVIOUS
    from rom.enriched.field import EnrichedField
    from rom.params import WingParams

    assert PREVIOUS.curvature == "paper"
    assert EnrichedField.build(WingParams(), PREVIOUS).nq + 1 == 44
