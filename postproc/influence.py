"""Basal velocity against the distance to the obstacle, and the influence length D_c.

The flow's Fr and Cd "at D_c" are measured in the volumes at the influence
length (scenes.md section 6): where, walking toward the obstacle, the basal
velocity stops growing and starts to drop. Same frame and units as
:mod:`postproc.granular` (X along the flume, Y normal to the base, Z across;
m, m/s); D_o >= 0 is the upstream distance from the obstacle face.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = [
    "basal_velocity_vs_distance",
    "transit_lag_s",
    "influence_length",
    "check_influence_rule",
    "D_C_RULES",
    "parabola_vertex",
]


def basal_velocity_vs_distance(pos: np.ndarray, vel: np.ndarray, x_face: float,
                               D_o: Sequence[float], z_centre: float = 0.10,
                               dx: float = 0.04, dz: float = 0.04, dy: float = 0.01,
                               base_y: float = 0.0, direction: int = 1):
    """Basal velocity (m/s, along the flow) at the centre for each upstream distance D_o (m).

    Volumes of :func:`basal_volume`. The velocity is ``direction * vx``
    averaged over the grains whose centres are inside. Returns
    ``(sum_u, count)`` so that snapshots can be summed; the mean is
    ``sum_u / count``.
    """
    D = np.asarray(D_o, dtype=float)
    band = ((pos[:, 1] >= base_y) & (pos[:, 1] < base_y + dy)
            & (pos[:, 2] >= z_centre - dz / 2) & (pos[:, 2] < z_centre + dz / 2))
    xb = pos[band, 0]
    ub = direction * vel[band, 0]
    Db = direction * (x_face - xb)            # upstream distance of each grain
    sums = np.zeros(D.size)
    counts = np.zeros(D.size)
    for k, d in enumerate(D):
        m = (Db > d - dx / 2) & (Db <= d + dx / 2)
        counts[k] = m.sum()
        sums[k] = ub[m].sum()
    return sums, counts


def transit_lag_s(D_o: Sequence[float], u: Sequence[float]) -> np.ndarray:
    """Time (s) the flow takes from each upstream distance D_o (m) to the face.

    ``lag(D) = integral_0^D dD' / u~(D')``, trapezoids on the D_o grid (from
    D = 0, where u~ is that of the first grid point), with ``u~(D)`` the
    running maximum of the velocity ``u`` (m/s) from upstream down to D. Why
    the running maximum: upstream of the velocity's peak the flow decelerates
    along the slope toward the face and u~ = u; inside the influence zone the
    grains slow down against the obstacle (u -> 0 in the dead zone), but the
    incoming discharge does not wait for them, so the signal keeps the peak
    speed there. Grid points with NaN velocity take the neighbours' maximum;
    NaN everywhere, or a non-positive u~, gives NaN lags.
    """
    D = np.asarray(D_o, dtype=float)
    v = np.asarray(u, dtype=float)
    if D.shape != v.shape or D.ndim != 1:
        raise ValueError("D_o and u must be 1-D of the same length")
    order = np.argsort(D)
    Ds, vs = D[order], np.where(np.isfinite(v[order]), v[order], -np.inf)
    u_run = np.maximum.accumulate(vs[::-1])[::-1]        # max over D' >= D
    with np.errstate(divide="ignore"):
        inv = np.where(u_run > 0, 1.0 / u_run, np.nan)
    x = np.concatenate(([0.0], Ds))
    y = np.concatenate(([inv[0]], inv))
    lag_sorted = np.concatenate(([0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))))[1:]
    out = np.empty_like(lag_sorted)
    out[order] = lag_sorted
    return out


D_C_RULES = ("stall", "drop")


def influence_length(D_o: Sequence[float], u_basal: Sequence[float], rule: str = "stall",
                     drop_frac: float = 0.05, stall_tol: float = 0.005) -> dict:
    """Influence length D_c (m) from the basal velocity u_b(D_o).

    scenes.md: walking toward the obstacle, "the basal velocity grows with
    decreasing D_o, stalls, then drops within the influence zone; D_c is
    chosen in the diffuse part". Let u_max be the largest basal velocity and
    D_peak its D_o. Two readings of "the diffuse part" (``rule``):

    * ``"stall"`` (default): the obstacle-side end of the stall. Walking from
      D_peak toward the obstacle, D_c is the last grid distance whose u_b is
      still within ``stall_tol`` (0.5 %) of u_max; the next one starts the
      drop. The tolerance keeps a flat, slightly noisy stall from moving D_c
      upstream to wherever its noise peaks. On our full-size flume it gives
      12 cm (14 cm with the box 2.5 mm taller), inside the study's diffuse
      band of 12-16 cm (its D_c: 15 cm); on a stall this flat the 2 cm step
      turns on a few tenths of a per cent of velocity.
    * ``"drop"``: the first grid distance, walking from D_peak toward the
      obstacle, where u_b has dropped by at least ``drop_frac`` (5 %) below
      u_max: where the obstacle's effect is already measurable, nearer the
      strong-influence zone (below 10 cm in the study).

    The value is a grid point (so the measurement volumes at D_c are those of
    the grid). ``D_peak_subgrid_m``, information only, is where the maximum
    lies between grid points (:func:`parabola_vertex` through it and its two
    neighbours; NaN at the grid's ends): on a profile with a distinct peak it
    tells how far the stall's end sits from the maximum; on a flat stall it is
    as unstable as the maximum itself, hence no rule of its own. NaN entries
    (empty volumes) are ignored. Both candidates are returned (``D_stall_m``,
    ``D_drop_m``); D_c is the one ``rule`` names.
    Each is NaN when u_b never leaves the stall (never drops by ``stall_tol``
    or ``drop_frac`` before the grid's end at the obstacle): then the grid
    saw no influence zone, and D_c is NaN.

    Returns
    -------
    dict: D_c_m, rule, D_peak_m, D_peak_subgrid_m, u_max_m_s, D_stall_m, stall_tol,
    D_drop_m, drop_frac
    """
    check_influence_rule(rule, drop_frac, stall_tol)
    D = np.asarray(D_o, dtype=float)
    u = np.asarray(u_basal, dtype=float)
    order = np.argsort(D)
    D, u = D[order], u[order]
    ok = np.isfinite(u)
    out = {"D_c_m": float("nan"), "rule": rule, "D_peak_m": float("nan"), "D_peak_subgrid_m": float("nan"),
           "u_max_m_s": float("nan"), "D_stall_m": float("nan"), "stall_tol": stall_tol,
           "D_drop_m": float("nan"), "drop_frac": drop_frac}
    if not ok.any():
        return out
    ipk = int(np.flatnonzero(ok)[np.argmax(u[ok])])
    umax = float(u[ipk])
    i_stall, dropped = ipk, False
    for k in range(ipk - 1, -1, -1):
        if not ok[k]:
            continue
        if u[k] < (1.0 - stall_tol) * umax:
            dropped = True
            break
        i_stall = k
    D_drop = float("nan")
    for k in range(ipk - 1, -1, -1):
        if ok[k] and u[k] <= (1.0 - drop_frac) * umax:
            D_drop = float(D[k])
            break
    i3 = [ipk - 1, ipk, ipk + 1]
    D_vertex = (parabola_vertex(D[i3], u[i3]) if 0 < ipk < D.size - 1 and ok[i3].all()
                else float("nan"))
    out.update(D_peak_m=float(D[ipk]), u_max_m_s=umax, D_peak_subgrid_m=D_vertex,
               D_stall_m=float(D[i_stall]) if dropped else float("nan"),
               D_drop_m=D_drop)
    out["D_c_m"] = out["D_stall_m"] if rule == "stall" else D_drop
    return out


def parabola_vertex(x: Sequence[float], y: Sequence[float]) -> float:
    """Abscissa of the extremum of the parabola through three points (any
    spacing, x in any unit); NaN when they are collinear or the parabola
    opens upward (no maximum). Clipped to the points' span."""
    (x0, x1, x2), (y0, y1, y2) = np.asarray(x, float), np.asarray(y, float)
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    if den == 0.0:
        return float("nan")
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2 ** 2 * (y0 - y1) + x1 ** 2 * (y2 - y0) + x0 ** 2 * (y1 - y2)) / den
    if not a < 0.0:
        return float("nan")
    return float(np.clip(-b / (2.0 * a), min(x0, x2), max(x0, x2)))


def check_influence_rule(rule: str, drop_frac: float, stall_tol: float) -> None:
    """ValueError naming the parameter and its allowed range (postproc.D_c_rule, ...)."""
    if rule not in D_C_RULES:
        raise ValueError(f"postproc.D_c_rule = {rule!r}: allowed values are {list(D_C_RULES)}")
    if not 0.0 < float(drop_frac) < 1.0:
        raise ValueError(f"postproc.drop_frac = {drop_frac!r}: must be in (0, 1)")
    if not 0.0 <= float(stall_tol) < float(drop_frac):
        raise ValueError(f"postproc.stall_tol = {stall_tol!r}: must be in [0, drop_frac = "
                         f"{drop_frac}) (the stall ends before the drop)")
