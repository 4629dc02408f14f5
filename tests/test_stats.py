"""Intervals and CEP (hgg.results.stats) against bounds computed by hand from their formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.results.stats import cep, mean_ci, wilson

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def _wilson_by_hand(k: int, n: int) -> tuple[float, float]:
    """Wilson score bounds, (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), in %."""
    p, z2 = k / n, Z95 * Z95
    centre = p + z2 / (2 * n)
    half = Z95 * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return 100 * (centre - half) / (1 + z2 / n), 100 * (centre + half) / (1 + z2 / n)


@pytest.mark.parametrize("k, n", [(4961, 5000), (97, 100), (1, 3), (5000, 5000), (0, 20),
                                  (14, 5000)])
def test_wilson_matches_the_formula(k, n):
    lo, hi = wilson(k, n)
    want_lo, want_hi = _wilson_by_hand(k, n)
    assert lo == pytest.approx(want_lo, abs=1e-9)
    assert hi == pytest.approx(want_hi, abs=1e-9)
    assert 0.0 <= lo <= 100.0 * k / n <= hi <= 100.0


def test_wilson_worked_numbers():
    # 0 of 20: upper bound z^2 / (n + z^2) = 3.8415 / 23.8415
    assert wilson(0, 20) == pytest.approx((0.0, 16.1125), abs=1e-4)
    # 4961 of 5000 (99.22 %): about +-0.25 points, as the issue says
    lo, hi = wilson(4961, 5000)
    assert (round(lo, 2), round(hi, 2)) == (98.94, 99.43)
    with pytest.raises(ValueError):
        wilson(3, 2)
    with pytest.raises(ValueError):
        wilson(0, 0)


def test_mean_ci_student_t():
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    lo, hi = mean_ci(x)
    half = 2.7764451051977987 * math.sqrt(2.5) / math.sqrt(5)  # t(0.975, 4) s / sqrt(n)
    assert (lo, hi) == pytest.approx((3.0 - half, 3.0 + half))
    assert mean_ci([7.0]) == (7.0, 7.0)
    assert all(math.isnan(v) for v in mean_ci([]))


def test_cep_is_the_radius_quantile_about_the_target():
    # ten impacts at radii 1..10 m in assorted directions
    r = np.arange(1.0, 11.0)
    ang = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    north, east = r * np.cos(ang), r * np.sin(ang)
    assert cep(north, east, 0.5) == pytest.approx(5.5)
    assert cep(north, east, 0.9) == pytest.approx(9.1)
    assert cep(north, east, 1.0) == pytest.approx(10.0)
    # target-centred: a cluster far from the target has a large CEP, whatever its spread
    assert cep(north + 1000.0, east, 0.5) > 990.0
    assert math.isnan(cep([], [], 0.5))
    with pytest.raises(ValueError):
        cep(north, east, 0.0)
