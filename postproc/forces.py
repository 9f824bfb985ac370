"""Force-history reductions: smoothing, noise, steady plateau, F_palier (scenes.md section 6).

Units: times in s, forces in N. All functions are pure (no I/O, inputs unchanged).
"""

from __future__ import annotations

import warnings
from collections import deque
from dataclasses import dataclass, asdict
from typing import Optional

import numpy as np

__all__ = [
    "moving_average_centered",
    "sigma_about_smoothed",
    "Plateau",
    "detect_plateau",
    "block_average",
    "plateau_force",
    "hydrograph",
    "first_time_at_or_below",
]


def _as_time_series(t_s, f):
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(f, dtype=float)
    if t.ndim != 1 or t.shape != y.shape:
        raise ValueError(f"time and signal must be 1-D of equal length, got {t.shape}, {y.shape}")
    if t.size and np.any(np.diff(t) < 0):
        raise ValueError("time must be non-decreasing")
    return t, y


def moving_average_centered(t_s, f, dt_s: float) -> np.ndarray:
    """Centred moving average of width ``dt_s`` (s).

    Each output point is the mean of the raw points whose time lies within
    ``dt_s / 2`` on both sides (inclusive), as in scenes.md section 6. Works for
    non-uniform sampling. Near the ends the window is cut by the series ends
    (fewer points, not padded). O(n) via cumulative sums.

    Returns an array of the same length and unit as ``f``.
    """
    t, y = _as_time_series(t_s, f)
    if dt_s <= 0:
        raise ValueError("dt_s must be > 0")
    half = 0.5 * dt_s
    eps = 1e-9 * dt_s  # points exactly dt_s/2 away (uniform sampling) are inside
    lo = np.searchsorted(t, t - half - eps, side="left")
    hi = np.searchsorted(t, t + half + eps, side="right")
    c = np.concatenate([[0.0], np.cumsum(y)])
    return (c[hi] - c[lo]) / (hi - lo)


def sigma_about_smoothed(raw, smoothed, mask=None) -> float:
    """sigma_mg (unit of the signal): standard deviation of raw about smoothed.

    ``sqrt(mean((raw - smoothed)^2))`` over the points selected by ``mask``
    (all by default), i.e. the RMS residual (ddof = 0).
    """
    r = np.asarray(raw, dtype=float) - np.asarray(smoothed, dtype=float)
    if mask is not None:
        r = r[np.asarray(mask, dtype=bool)]
    if r.size == 0:
        return float("nan")
    return float(np.sqrt(np.mean(r * r)))


@dataclass(frozen=True)
class Plateau:
    """A steady window of a force history.

    ``i_start``/``i_end`` are inclusive indices; ``t_start_s``/``t_end_s`` the
    matching times (s); ``level_N`` the mean smoothed force in the window and
    ``band_N`` the half-width of the band it stays in (N).
    """

    i_start: int
    i_end: int
    t_start_s: float
    t_end_s: float
    level_N: float
    band_N: float

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s

    def mask(self, n: int) -> np.ndarray:
        m = np.zeros(n, dtype=bool)
        m[self.i_start:self.i_end + 1] = True
        return m

    def as_dict(self) -> dict:
        d = asdict(self)
        d["duration_s"] = self.duration_s
        return d


def _longest_window_within(y: np.ndarray, width: float, valid: np.ndarray):
    """Longest run [i, j] of valid points with max(y[i..j]) - min(y[i..j]) <= width.

    Two pointers and monotonic deques, O(n). Returns (i, j) or None.
    """
    best = None
    best_len = 0
    i = 0
    maxq: deque = deque()
    minq: deque = deque()
    n = y.size
    for j in range(n):
        if not valid[j]:
            maxq.clear()
            minq.clear()
            i = j + 1
            continue
        v = y[j]
        while maxq and y[maxq[-1]] <= v:
            maxq.pop()
        maxq.append(j)
        while minq and y[minq[-1]] >= v:
            minq.pop()
        minq.append(j)
        while y[maxq[0]] - y[minq[0]] > width:
            i += 1
            if maxq[0] < i:
                maxq.popleft()
            if minq[0] < i:
                minq.popleft()
        if j - i + 1 > best_len:
            best_len = j - i + 1
            best = (i, j)
    return best


def detect_plateau(t_s, smoothed, rel_band: float = 0.10, abs_band_N: float = 0.0,
                   edge_s: float = 0.0, max_iter: int = 10, min_level_frac: float = 0.2) -> Plateau:
    """Steady plateau of a smoothed force history.

    Criterion (documented choice; scenes.md only says "steady phase"): the
    plateau is the **longest contiguous window in which the smoothed force
    stays within a band of half-width** ``band = max(rel_band * |level|,
    abs_band_N)``, where ``level`` is the mean smoothed force in that window.
    Since the band depends on the level, the window is found by fixed-point
    iteration, starting from ``level = max |smoothed|`` (a wider band); it
    stops when the window no longer changes (in practice 2 to 4 passes).

    The window's ends are then trimmed until both lie within ``level +- band``
    (so a transient ramp enters the window by at most ``band / slope`` in time).

    Points closer than ``edge_s`` (s) to either end of the series are not
    eligible (use ``dt_s / 2`` there: the moving average is one-sided), nor
    are points where the smoothed force is below ``min_level_frac`` times its
    maximum: before the flow reaches the obstacle and after it has gone the
    force is (near) zero and perfectly "steady", but it is not the plateau.

    Parameters
    ----------
    t_s : array, s
    smoothed : array, N (the output of :func:`moving_average_centered`)
    rel_band : float
        Half-width of the band relative to the level (default 10 %).
    abs_band_N : float
        Absolute floor of the band half-width (N), for a level near zero.

    Returns
    -------
    Plateau
    """
    t, y = _as_time_series(t_s, smoothed)
    if t.size == 0:
        raise ValueError("empty series")
    valid = np.isfinite(y) & (t >= t[0] + edge_s) & (t <= t[-1] - edge_s)
    if not valid.any():
        raise ValueError("no point left after excluding the edges")
    if min_level_frac > 0:
        peak = float(np.max(np.abs(y[valid])))
        valid &= np.abs(y) >= min_level_frac * peak
        if not valid.any() or peak == 0:
            raise ValueError("no force above min_level_frac of the peak (the flow never arrived?)")
    level = float(np.max(np.abs(y[valid])))
    window = None
    for _ in range(max_iter):
        band = max(rel_band * abs(level), abs_band_N)
        w = _longest_window_within(y, 2.0 * band, valid)
        if w is None:
            break
        new_level = float(np.mean(y[w[0]:w[1] + 1]))
        if w == window:
            level = new_level
            break
        window, level = w, new_level
    if window is None:
        raise ValueError("no plateau found")
    # Trim the ends so that both lie within +-band of the level (the longest-window
    # search only bounds max - min by 2 band, which lets a ramp's first points in).
    i0, i1 = window
    for _ in range(max_iter):
        band = max(rel_band * abs(level), abs_band_N)
        j0, j1 = i0, i1
        while j0 < j1 and abs(y[j0] - level) > band:
            j0 += 1
        while j1 > j0 and abs(y[j1] - level) > band:
            j1 -= 1
        new_level = float(np.mean(y[j0:j1 + 1]))
        if (j0, j1) == (i0, i1) and new_level == level:
            break
        i0, i1, level = j0, j1, new_level
    band = max(rel_band * abs(level), abs_band_N)
    return Plateau(int(i0), int(i1), float(t[i0]), float(t[i1]), level, band)


def block_average(t_s, f, t_start_s: float, t_end_s: float, block_s: float,
                  min_blocks: int = 4):
    """Mean of ``f`` over [t_start_s, t_end_s] and its standard error by block averages.

    The window is cut into consecutive blocks of duration ``block_s`` (s); the
    standard error of the mean is ``std(block means, ddof=1) / sqrt(n_blocks)``,
    which accounts for correlated noise as long as ``block_s`` exceeds the
    correlation time (use the smoothing width dt_s, or longer). If the window
    holds fewer than ``min_blocks`` blocks, the block length is shortened to
    give ``min_blocks`` (with a warning). A trailing partial block shorter than
    half a block is merged into nothing (dropped from the error estimate only).

    Returns
    -------
    (mean, sem, n_blocks, block_s_used)
        ``mean`` is the plain mean of the raw points in the window (unit of f),
        ``sem`` its standard error (unit of f).
    """
    t, y = _as_time_series(t_s, f)
    m = (t >= t_start_s) & (t <= t_end_s)
    if m.sum() < 2:
        raise ValueError("fewer than 2 points in the averaging window")
    tw, yw = t[m], y[m]
    mean = float(np.mean(yw))
    span = t_end_s - t_start_s
    if span <= 0:
        raise ValueError("empty averaging window")
    nb = int(np.floor(span / block_s + 1e-9))
    if nb < min_blocks:
        warnings.warn(f"plateau of {span:.4g} s holds {nb} blocks of {block_s:.4g} s; "
                      f"using {min_blocks} blocks of {span / min_blocks:.4g} s", stacklevel=2)
        nb = min_blocks
        block_s = span / nb
    k = np.minimum(((tw - t_start_s) / block_s).astype(int), nb - 1)
    counts = np.bincount(k, minlength=nb)
    sums = np.bincount(k, weights=yw, minlength=nb)
    ok = counts > 0
    means = sums[ok] / counts[ok]
    nb_used = int(ok.sum())
    sem = float(np.std(means, ddof=1) / np.sqrt(nb_used)) if nb_used > 1 else float("nan")
    return mean, sem, nb_used, float(block_s)


def plateau_force(t_s, fx_N, dt_s: float, rel_band: float = 0.10,
                  abs_band_N: float = 0.0, block_s: Optional[float] = None,
                  plateau: Optional[tuple] = None) -> dict:
    """The force-plateau reduction of scenes.md section 6, in one call.

    Steps: centred moving average of width ``dt_s`` (s); plateau by
    :func:`detect_plateau` (or the given ``plateau = (t_start_s, t_end_s)``);
    ``F_palier`` = mean of the **raw** force over the plateau; its uncertainty
    by :func:`block_average` with blocks of ``block_s`` (default ``dt_s``);
    ``sigma_mg`` = RMS of raw minus smoothed over the plateau.

    Returns
    -------
    dict
        ``F_palier_N``, ``F_palier_sem_N``, ``sigma_mg_N``, ``sigma_mg_rel``
        (sigma_mg / F_palier), ``t_start_s``, ``t_end_s``, ``duration_s``,
        ``band_N``, ``rel_band``, ``dt_s``, ``block_s``, ``n_blocks``,
        and ``smoothed`` (the smoothed series, N).
    """
    t, y = _as_time_series(t_s, fx_N)
    s = moving_average_centered(t, y, dt_s)
    if plateau is None:
        p = detect_plateau(t, s, rel_band=rel_band, abs_band_N=abs_band_N, edge_s=dt_s / 2)
    else:
        t0, t1 = plateau
        idx = np.flatnonzero((t >= t0) & (t <= t1))
        if idx.size < 2:
            raise ValueError(f"fewer than 2 points in the given plateau {plateau}")
        lvl = float(np.mean(s[idx]))
        p = Plateau(int(idx[0]), int(idx[-1]), float(t[idx[0]]), float(t[idx[-1]]), lvl,
                    max(rel_band * abs(lvl), abs_band_N))
    mask = p.mask(t.size)
    mean, sem, nb, bs = block_average(t, y, p.t_start_s, p.t_end_s,
                                      dt_s if block_s is None else block_s)
    sig = sigma_about_smoothed(y, s, mask)
    return {
        "F_palier_N": mean,
        "F_palier_sem_N": sem,
        "sigma_mg_N": sig,
        "sigma_mg_rel": sig / abs(mean) if mean else float("nan"),
        "t_start_s": p.t_start_s,
        "t_end_s": p.t_end_s,
        "duration_s": p.duration_s,
        "band_N": p.band_N,
        "rel_band": rel_band,
        "dt_s": dt_s,
        "block_s": bs,
        "n_blocks": nb,
        "plateau_detected": plateau is None,
        "smoothed": s,
    }


def hydrograph(t_s, fx_N, dt_s: float, frac: float = 0.1) -> dict:
    """The shape of a force history (a surge against a steady plateau): the
    peak of the force smoothed over ``dt_s`` (s), its time, and the first and
    last times the smoothed force is at least ``frac`` x the peak; ``duration_s``
    is the time between them.  Forces in N, times in s."""
    t, y = _as_time_series(t_s, fx_N)
    if t.size == 0:
        raise ValueError("empty force series")
    if not 0.0 < frac < 1.0:
        raise ValueError(f"frac = {frac}, allowed 0 < frac < 1")
    sm = moving_average_centered(t, y, dt_s)
    i = int(np.argmax(sm))
    above = np.flatnonzero(sm >= frac * sm[i])
    return {"peak_N": float(sm[i]), "t_peak_s": float(t[i]), "t_rise_s": float(t[above[0]]),
            "t_fall_s": float(t[above[-1]]), "duration_s": float(t[above[-1]] - t[above[0]]),
            "frac": frac, "dt_s": dt_s}


def first_time_at_or_below(t_s, y, level: float) -> float | None:
    """The first time (s) a sampled series ``y(t_s)`` comes down to ``level``,
    linearly interpolated between the two samples around the crossing (the
    snapshots of a run are coarse: 0.05 s in the full flume); None if it never
    does.  A series that starts at or below ``level`` gives its first time."""
    t, v = _as_time_series(t_s, y)
    below = np.flatnonzero(v <= level)
    if below.size == 0:
        return None
    k = int(below[0])
    if k == 0:
        return float(t[0])
    t0, t1, v0, v1 = t[k - 1], t[k], v[k - 1], v[k]
    return float(t0 + (t1 - t0) * (v0 - level) / (v0 - v1))
