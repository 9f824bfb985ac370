"""Force reductions on signals with a known plateau and noise."""

import numpy as np
import pytest

from postproc.forces import (block_average, detect_plateau, first_time_at_or_below, hydrograph, moving_average_centered,
                             plateau_force, sigma_about_smoothed)


def test_moving_average_definition():
    t = np.arange(0, 1.0001, 0.01)
    f = 3.0 * t + 1.0
    s = moving_average_centered(t, f, 0.1)          # 11 points per window inside
    inner = (t >= 0.05 - 1e-12) & (t <= 0.95 + 1e-12)
    np.testing.assert_allclose(s[inner], f[inner], atol=1e-12)   # linear is reproduced
    # first point: mean of t = 0 .. 0.05 (6 points)
    assert s[0] == pytest.approx(np.mean(f[:6]), abs=1e-12)
    # brute force on a random non-uniform series
    rng = np.random.default_rng(1)
    tt = np.sort(rng.uniform(0, 1, 300))
    ff = rng.normal(size=300)
    ref = np.array([ff[np.abs(tt - x) <= 0.05].mean() for x in tt])
    np.testing.assert_allclose(moving_average_centered(tt, ff, 0.1), ref, atol=1e-12)


def _cannon_like(seed=0, sigma=0.5, F=10.0, dt=1e-3):
    """Rise to a peak, a plateau at F on [0.30, 0.80] s, then a fall; white noise sigma."""
    t = np.arange(0, 1.0, dt)
    clean = np.where(t < 0.1, 15 * t / 0.1, 0.0)
    clean = np.where((t >= 0.1) & (t < 0.3), 15 - 5 * (t - 0.1) / 0.2, clean)
    clean = np.where((t >= 0.3) & (t <= 0.8), F, clean)
    clean = np.where(t > 0.8, F * np.exp(-(t - 0.8) / 0.03), clean)
    noise = np.random.default_rng(seed).normal(0, sigma, t.size)
    return t, clean, clean + noise


def test_plateau_window_level_and_noise():
    t, clean, raw = _cannon_like()
    res = plateau_force(t, raw, dt_s=0.025, rel_band=0.05)
    # window edges: the ramp before 0.30 s falls at 25 N/s, so it enters the
    # +-5 % band (0.5 N) at most 0.02 s early, plus the smoothing half-width
    assert res["t_start_s"] == pytest.approx(0.30, abs=0.03)
    assert res["t_end_s"] == pytest.approx(0.80, abs=0.0125)
    # F_palier: true 10 N; SE about 0.5/sqrt(500) = 0.022 N
    assert abs(res["F_palier_N"] - 10.0) < 3 * res["F_palier_sem_N"] + 1e-3
    assert abs(res["F_palier_N"] - 10.0) < 0.1
    # sigma_mg: white noise 0.5 N, smoothing over 25 points removes ~1/25 of the variance
    assert res["sigma_mg_N"] == pytest.approx(0.5 * np.sqrt(1 - 1 / 25), rel=0.06)
    assert res["sigma_mg_rel"] == pytest.approx(res["sigma_mg_N"] / res["F_palier_N"])


def test_block_error_is_calibrated():
    # Over many noise draws the block SE matches the true scatter of the mean.
    t = np.arange(0, 1.0, 1e-3)
    means, sems = [], []
    for seed in range(200):
        y = 5.0 + np.random.default_rng(seed).normal(0, 1.0, t.size)
        m, se, nb, bs = block_average(t, y, 0.0, 1.0, 0.05)
        means.append(m)
        sems.append(se)
    assert nb == 20 and bs == pytest.approx(0.05)
    true_se = 1.0 / np.sqrt(t.size)
    assert np.std(means) == pytest.approx(true_se, rel=0.15)
    assert np.mean(sems) == pytest.approx(true_se, rel=0.1)


def test_block_error_sees_correlated_noise():
    # AR(1) noise with correlation time ~ 10 ms: naive SE underestimates, blocks of 50 ms do not.
    rng = np.random.default_rng(3)
    n, phi = 20000, np.exp(-1e-3 / 0.01)
    e = rng.normal(0, 1, n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = phi * x[i - 1] + np.sqrt(1 - phi ** 2) * e[i]
    t = np.arange(n) * 1e-3
    true_se = np.sqrt((1 + phi) / (1 - phi) / n)        # AR(1) variance of the mean
    _, se, _, _ = block_average(t, x, 0, t[-1], 0.1)
    assert se == pytest.approx(true_se, rel=0.35)
    assert se > 2.5 / np.sqrt(n)


def test_detect_plateau_on_clean_signal_and_imposed_window():
    t, clean, _ = _cannon_like(sigma=0.0)
    s = moving_average_centered(t, clean, 0.005)
    p = detect_plateau(t, s, rel_band=0.02, edge_s=0.0025)
    # band 0.2 N on a 25 N/s ramp: 8 ms early at most, plus 2.5 ms smoothing
    assert 0.30 - 0.0105 <= p.t_start_s <= 0.30 + 0.0025
    assert p.t_end_s == pytest.approx(0.80, abs=0.003)
    assert p.level_N == pytest.approx(10.0, rel=1e-3)
    res = plateau_force(t, clean, 0.025, plateau=(0.4, 0.7))
    assert res["F_palier_N"] == pytest.approx(10.0) and not res["plateau_detected"]
    assert res["t_start_s"] == pytest.approx(0.4) and res["t_end_s"] == pytest.approx(0.7, abs=1e-3)


def test_sigma_about_smoothed():
    assert sigma_about_smoothed([1, 3, 1, 3], [2, 2, 2, 2]) == pytest.approx(1.0)
    assert sigma_about_smoothed([1, 3, 5], [2, 2, 2], mask=[True, True, False]) == pytest.approx(1.0)


def test_first_time_at_or_below_interpolates_between_snapshots():
    """A reservoir emptying linearly from 1 to 0 over [0.2, 1.2] s, sampled every
    0.05 s: half empty at 0.7 s, 90 % at 1.1 s, found between the samples."""
    t = np.arange(0.0, 1.5001, 0.05) + 0.013          # crossings fall between samples
    frac = np.clip(1.0 - (t - 0.2), 0.0, 1.0)
    assert first_time_at_or_below(t, frac, 0.5) == pytest.approx(0.7, abs=1e-9)
    assert first_time_at_or_below(t, frac, 0.1) == pytest.approx(1.1, abs=1e-9)
    assert first_time_at_or_below(t, frac, -0.1) is None
    assert first_time_at_or_below(t, frac, 1.0) == pytest.approx(t[0])


def test_hydrograph_of_a_triangular_surge():
    """A triangle 0 -> 20 N over [0.5, 0.7] s, back to 0 at 1.1 s: its peak,
    and the times at 10 % of it (the smoothing is short against the ramps)."""
    t = np.arange(0, 2.0, 1e-4)
    f = np.interp(t, [0, 0.5, 0.7, 1.1, 2.0], [0, 0, 20, 0, 0])
    h = hydrograph(t, f, dt_s=0.01, frac=0.1)
    assert h["peak_N"] == pytest.approx(20.0, rel=0.01)
    assert h["t_peak_s"] == pytest.approx(0.7, abs=2e-3)
    assert h["t_rise_s"] == pytest.approx(0.52, abs=2e-3)
    assert h["t_fall_s"] == pytest.approx(1.06, abs=2e-3)
    assert h["duration_s"] == pytest.approx(0.54, abs=4e-3)
    with pytest.raises(ValueError, match="frac"):
        hydrograph(t, f, dt_s=0.01, frac=1.5)
