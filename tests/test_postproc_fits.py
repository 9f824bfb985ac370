"""Power-law fits with known a and b."""

import numpy as np
import pytest

from postproc.fits import STUDY_FR_RANGES, fit_by_ranges, fit_power_law


def test_exact_power_law():
    Fr = np.linspace(1.6, 4.4, 8)
    f = fit_power_law(Fr, 3.5 * Fr ** -0.8)
    assert f.a == pytest.approx(3.5, rel=1e-12) and f.b == pytest.approx(0.8, rel=1e-12)
    assert f.r2 == pytest.approx(1.0) and f.r2_linear == pytest.approx(1.0)
    assert f.n == 8 and f.fr_min == pytest.approx(1.6) and f.fr_max == pytest.approx(4.4)


def test_noisy_power_law_confidence_intervals_cover():
    # 5 % lognormal noise; the 95 % CIs must cover the truth about 95 % of the time.
    a0, b0 = 2.0, 0.5
    Fr = np.linspace(1.6, 11.2, 25)
    cover_a = cover_b = 0
    n = 400
    for seed in range(n):
        Cd = a0 * Fr ** -b0 * np.exp(np.random.default_rng(seed).normal(0, 0.05, Fr.size))
        f = fit_power_law(Fr, Cd)
        cover_a += f.a_ci[0] <= a0 <= f.a_ci[1]
        cover_b += f.b_ci[0] <= b0 <= f.b_ci[1]
        assert f.a_ci[0] < f.a < f.a_ci[1]
    assert 0.92 <= cover_a / n <= 0.98
    assert 0.92 <= cover_b / n <= 0.98
    f = fit_power_law(Fr, a0 * Fr ** -b0 * np.exp(np.random.default_rng(0).normal(0, 0.05, Fr.size)))
    assert f.a == pytest.approx(a0, rel=0.05) and f.b == pytest.approx(b0, abs=0.05)
    assert 0.9 < f.r2 < 1.0


def test_fit_by_ranges_piecewise():
    Fr = np.concatenate([np.linspace(0.32, 1.5, 6), np.linspace(1.8, 4.4, 7),
                         np.linspace(4.8, 7.2, 7), np.linspace(7.6, 11.2, 2)])
    Cd = np.where(Fr <= 1.6, 4.0 * Fr ** -1.0, np.where(Fr <= 4.4, 3.0 * Fr ** -0.5, 2.0 * Fr ** -0.2))
    fits = fit_by_ranges(Fr, Cd, STUDY_FR_RANGES)
    assert len(fits) == 4 and fits[3] is None              # 2 points only
    for f, (a, b) in zip(fits[:3], [(4.0, 1.0), (3.0, 0.5), (2.0, 0.2)]):
        assert f.a == pytest.approx(a, rel=1e-9) and f.b == pytest.approx(b, rel=1e-9)


def test_fit_needs_three_points():
    with pytest.raises(ValueError):
        fit_power_law([1, 2], [1, 0.5])


def test_seeds_of_one_fr_give_no_fit():
    """Three seeds at one Fr hold no exponent: fit_power_law says so, fit_by_ranges
    gives None for that range (a sweep of one Fr and many seeds builds its table)."""
    with pytest.raises(ValueError, match="two Fr at least"):
        fit_power_law([4.8, 4.8, 4.8], [1.7, 1.8, 1.75])
    fits = fit_by_ranges([4.8] * 12 + [1.6, 2.0, 2.4], [1.8] * 12 + [3.0, 2.8, 2.6], [(1.6, 2.4), (4.4, 11.2)])
    assert fits[0] is not None and fits[1] is None
