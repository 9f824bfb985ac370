"""Power-law fits Cd = a Fr^(-b) by Fr range (scenes.md section 6).

Least squares in log space: ``ln Cd = ln a - b ln Fr`` (scipy.stats.linregress),
so each point has the same relative weight. Confidence intervals use the
t-distribution with n - 2 degrees of freedom: symmetric for b, and
``a * exp(+- t se(ln a))`` (asymmetric) for a. R^2 is that of the log-log
regression; ``r2_linear`` (1 - SS_res / SS_tot on Cd itself) is given too.
"""

from __future__ import annotations

from dataclasses import dataclass, asdict
from typing import Sequence

import numpy as np

__all__ = ["PowerLawFit", "fit_power_law", "fit_by_ranges", "STUDY_FR_RANGES"]

#: Fr ranges of the study: slow drag, then three cannon ranges.
STUDY_FR_RANGES = ((0.32, 1.6), (1.6, 4.4), (4.8, 7.2), (7.6, 11.2))


@dataclass(frozen=True)
class PowerLawFit:
    """Result of a fit Cd = a Fr^-b. CIs at level ``confidence``."""

    a: float
    b: float
    a_ci: tuple
    b_ci: tuple
    a_se_log: float     # standard error of ln a
    b_se: float
    r2: float           # log-log R^2
    r2_linear: float
    n: int
    fr_min: float
    fr_max: float
    confidence: float

    def predict(self, Fr):
        return self.a * np.asarray(Fr, dtype=float) ** (-self.b)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["a_ci"] = list(self.a_ci)
        d["b_ci"] = list(self.b_ci)
        return d


def fit_power_law(Fr: Sequence[float], Cd: Sequence[float],
                  confidence: float = 0.95) -> PowerLawFit:
    """Fit Cd = a Fr^(-b) by least squares on (ln Fr, ln Cd); needs n >= 3 points > 0
    at two Fr at least (seeds of one Fr give no exponent)."""
    x = np.asarray(Fr, dtype=float)
    y = np.asarray(Cd, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    n = x.size
    if n < 3:
        raise ValueError(f"need at least 3 positive points for a fit with CIs, got {n}")
    if np.unique(x).size < 2:
        raise ValueError(f"need points at two Fr at least for a fit, got {n} at Fr {x[0]:g} only")
    lx, ly = np.log(x), np.log(y)
    from scipy import stats  # here, not at import: the workflow imports postproc to build its DAG
    res = stats.linregress(lx, ly)
    b = -res.slope
    a = float(np.exp(res.intercept))
    t = stats.t.ppf(0.5 + confidence / 2, n - 2)
    b_ci = (b - t * res.stderr, b + t * res.stderr)
    a_ci = (float(np.exp(res.intercept - t * res.intercept_stderr)),
            float(np.exp(res.intercept + t * res.intercept_stderr)))
    pred = a * x ** (-b)
    ss_res = float(np.sum((y - pred) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2_lin = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    return PowerLawFit(a=a, b=float(b), a_ci=a_ci, b_ci=(float(b_ci[0]), float(b_ci[1])),
                       a_se_log=float(res.intercept_stderr), b_se=float(res.stderr),
                       r2=float(res.rvalue ** 2), r2_linear=r2_lin, n=int(n),
                       fr_min=float(x.min()), fr_max=float(x.max()), confidence=confidence)


def fit_by_ranges(Fr: Sequence[float], Cd: Sequence[float],
                  ranges=STUDY_FR_RANGES, confidence: float = 0.95) -> list:
    """One :class:`PowerLawFit` per Fr range ``(lo, hi)`` (inclusive bounds).

    Ranges with fewer than 3 points, or with points at one Fr only (the seeds
    of one point), give ``None`` in the returned list (aligned with ``ranges``).
    """
    x = np.asarray(Fr, dtype=float)
    y = np.asarray(Cd, dtype=float)
    out = []
    for lo, hi in ranges:
        m = (x >= lo - 1e-12) & (x <= hi + 1e-12)
        out.append(fit_power_law(x[m], y[m], confidence) if m.sum() >= 3 and np.unique(x[m]).size >= 2 else None)
    return out
