"""Contact-network reductions: persistence and normal-state counts (scenes.md section 6).

Contact persistence = mean contact duration / mean residence time of a grain in
the flow zone. Both are measured by following keys (a contact's pair of grain
ids, a grain's id) through a series of snapshots with :class:`IntervalTracker`,
whose memory is that of the currently open intervals only.

Sampling assumptions (documented): snapshots are taken at a uniform interval
dt_dump; an interval present in k consecutive snapshots lasts ``k * dt_dump``
(the midpoint estimate between ``(k-1) dt_dump`` and ``(k+1) dt_dump``); a
contact that breaks and re-forms between two snapshots is seen as one;
intervals already open at the first snapshot or still open at the last one are
censored and left out of the mean (their number is reported).

Normal states are those of contact_laws.md: 1 loading on k1, 2 un/reloading
on k2 (F_n > 0), 3 on k2 with F_n < 0 (adhesive law) or no force with
delta_n < delta_c (non-adhesive law), 4 on the -k3 line (adhesive law).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

__all__ = ["pair_keys", "IntervalTracker", "count_by_state", "NORMAL_STATES",
           "contact_persistence"]

NORMAL_STATES = {
    1: "loading (k1)",
    2: "un/reloading on k2, F_n > 0",
    3: "on k2 with F_n < 0 (adhesive) / no force, delta_n < delta_c (non-adhesive)",
    4: "adhesive branch -k3 delta_n",
}


def pair_keys(id1, id2) -> np.ndarray:
    """Order-independent int64 key of each contact (ids must be < 2**31)."""
    a = np.asarray(id1).astype(np.int64)
    b = np.asarray(id2).astype(np.int64)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    if lo.size and (lo.min() < 0 or hi.max() >= 2 ** 31):
        raise ValueError("ids must be in [0, 2**31)")
    return (lo << 31) | hi


class IntervalTracker:
    """Follows integer keys through snapshots and measures how long each stays present.

    Call :meth:`update` with the keys present at each snapshot (in time order),
    then read :attr:`mean_duration_snapshots` or :meth:`mean_duration_s`.
    """

    def __init__(self):
        self._open = np.empty(0, dtype=np.int64)     # sorted keys currently present
        self._age = np.empty(0, dtype=np.int64)      # snapshots seen so far, per open key
        self._censored_start = np.empty(0, dtype=bool)
        self.n_updates = 0
        self.n_closed = 0
        self.n_censored = 0
        self._sum = 0.0
        self._sumsq = 0.0

    def update(self, keys, time_s: Optional[float] = None) -> None:
        k = np.unique(np.asarray(keys).astype(np.int64))
        first = self.n_updates == 0
        if time_s is not None:
            self._tlast = float(time_s)
            if first:
                self._tfirst = float(time_s)
        still = np.isin(self._open, k, assume_unique=True)
        ended = ~still
        # close the intervals that ended
        n_end = int(ended.sum())
        if n_end:
            ages = self._age[ended].astype(float)
            cens = self._censored_start[ended]
            ok = ~cens
            self._sum += float(ages[ok].sum())
            self._sumsq += float((ages[ok] ** 2).sum())
            self.n_closed += int(ok.sum())
            self.n_censored += int(cens.sum())
        cont_keys = self._open[still]
        cont_age = self._age[still] + 1
        cont_cens = self._censored_start[still]
        new = k[~np.isin(k, cont_keys, assume_unique=True)]
        self._open = np.concatenate([cont_keys, new])
        self._age = np.concatenate([cont_age, np.ones(new.size, dtype=np.int64)])
        self._censored_start = np.concatenate([cont_cens, np.full(new.size, first)])
        order = np.argsort(self._open, kind="stable")
        self._open, self._age = self._open[order], self._age[order]
        self._censored_start = self._censored_start[order]
        self.n_updates += 1

    @property
    def n_open(self) -> int:
        return int(self._open.size)

    @property
    def mean_duration_snapshots(self) -> float:
        """Mean duration of the closed, uncensored intervals, in snapshots."""
        return self._sum / self.n_closed if self.n_closed else float("nan")

    def dt_dump_s(self) -> float:
        """Mean snapshot interval (s) from the first and last update times."""
        if self.n_updates < 2 or not hasattr(self, "_tfirst"):
            return float("nan")
        return (self._tlast - self._tfirst) / (self.n_updates - 1)

    def mean_duration_s(self, dt_dump_s: Optional[float] = None) -> float:
        """Mean duration (s) = mean count x dt_dump (given, or from the update times)."""
        dt = self.dt_dump_s() if dt_dump_s is None else dt_dump_s
        return self.mean_duration_snapshots * dt

    def summary(self, dt_dump_s: Optional[float] = None) -> dict:
        return {"mean_duration_s": self.mean_duration_s(dt_dump_s),
                "mean_duration_snapshots": self.mean_duration_snapshots,
                "n_closed": self.n_closed,
                "n_censored": self.n_censored + self.n_open,
                "n_snapshots": self.n_updates}


def contact_persistence(mean_contact_duration_s: float, mean_residence_time_s: float) -> float:
    """Contact persistence (dimensionless) = mean contact duration / mean residence time."""
    return mean_contact_duration_s / mean_residence_time_s


def count_by_state(states) -> dict:
    """Number of contacts in each normal state (1-4, contact_laws.md).

    ``states`` is the per-contact state value (float from the dump, rounded to
    int). Returns ``{1: n1, 2: n2, 3: n3, 4: n4}`` plus any other value seen
    (reported, never silently dropped).
    """
    s = np.rint(np.asarray(states, dtype=float)).astype(np.int64)
    vals, counts = np.unique(s, return_counts=True)
    out = {k: 0 for k in NORMAL_STATES}
    for v, c in zip(vals.tolist(), counts.tolist()):
        out[int(v)] = int(c)
    return out
