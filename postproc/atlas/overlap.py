"""Where the two methods meet: both answers at one Fr (issue 30).

The study's split is the cannon at and above Fr 1.6, the slow drag below; the
overlap study (config/method_overlap.yaml, data/method_overlap/overlap.csv)
runs both at Fr 1.2-2.4, dry and at alpha_c 1. The two methods are not two
estimates of one number: they are two flows.

* **slow drag**: an obstacle moving at U through a bed at rest, h the bed's
  depth: the bed is sheared ahead of the face and heaps up against it, so it
  stands for an obstacle in (or pushed through) a slow, dense mass, a
  creeping deposit.
* **cannon**: a stream of thickness h_i and speed V_i hitting a fixed
  obstacle, decelerating into a dead zone: an obstacle hit by a flowing
  avalanche or debris flow.

The default stays the study's split, for the physics each range stands for (a
test pins it): the cannon at Fr >= 1.6 (its injected flow keeps its
thickness there; below, the study finds it does not), the slow drag below
(a bed at rest has no Fr of its own beyond the obstacle's speed). Inside the
overlap the look-up also gives the other method's value, from the overlap
table's seed means, ln Cd linear in ln Fr between its measured Fr, at its
measured alpha_c only.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["DEFAULT_SPLIT_FR", "PHYSICS", "default_method", "overlap_value"]

#: the study's split: the cannon at and above it, the slow drag below
DEFAULT_SPLIT_FR = 1.6
#: what each method's Cd stands for (printed beside its value)
PHYSICS = {
    "slow_drag": "an obstacle moving through a bed at rest (h the bed's depth): the bed heaps up "
                 "against the face; for an obstacle in, or pushed through, a slow dense mass",
    "cannon": "a flow of thickness h and speed U hitting a fixed obstacle, a dead zone ahead of "
              "it; for an obstacle hit by a flowing avalanche or debris flow",
}
_EPS = 1e-9


def default_method(Fr: float) -> str:
    """The method the look-up answers with when none is asked: the study's split."""
    return "cannon" if Fr >= DEFAULT_SPLIT_FR - _EPS else "slow_drag"


def overlap_value(table: pd.DataFrame, method: str, Fr: float, alpha_c: float) -> dict | None:
    """``method``'s Cd at (Fr, alpha_c) from the overlap table (columns method, Fr,
    alpha_c, Cd, Cd_sem): ln Cd linear in ln Fr between the two measured Fr that
    bracket Fr (exact at a measured one), its standard error likewise; None
    outside the table's Fr for that method or at an alpha_c it did not measure."""
    for c in ("method", "Fr", "alpha_c", "Cd", "Cd_sem"):
        if c not in table.columns:
            raise ValueError(f"overlap table: column {c!r} missing")
    t = table[(table["method"] == method)
              & np.isclose(table["alpha_c"].to_numpy(float), alpha_c, rtol=0, atol=_EPS)].sort_values("Fr")
    if t.empty:
        return None
    fr = t["Fr"].to_numpy(float)
    if not (fr[0] - _EPS <= Fr <= fr[-1] + _EPS):
        return None
    k = int(np.clip(np.searchsorted(fr, Fr), 1, len(fr) - 1)) if len(fr) > 1 else 0
    if len(fr) == 1 or abs(Fr - fr[k - 1]) <= _EPS:
        row = t.iloc[k - 1 if len(fr) > 1 else 0]
        cd, sem, w = float(row["Cd"]), float(row["Cd_sem"]), 0.0
    else:
        lo, hi = t.iloc[k - 1], t.iloc[k]
        w = (math.log(Fr) - math.log(lo["Fr"])) / (math.log(hi["Fr"]) - math.log(lo["Fr"]))
        cd = math.exp((1 - w) * math.log(lo["Cd"]) + w * math.log(hi["Cd"]))
        rel = (1 - w) * lo["Cd_sem"] / lo["Cd"] + w * hi["Cd_sem"] / hi["Cd"]
        sem = cd * float(rel)
    return {"method": method, "Cd": cd, "Cd_sem": sem, "Fr": float(Fr), "alpha_c": float(alpha_c),
            "physics": PHYSICS[method], "source": "overlap study (seed means, ln Cd linear in ln Fr)"}
