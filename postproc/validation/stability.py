"""The stability table of the hard cases (config stability), from the
results of instrumented runs (postproc.validation.reductions.stability_checks).

Per case: outcome (ran / stopped by the guard / failed), the expected
outcome, the energy balance (input, dissipated fraction, most negative
dissipation: energy created), the largest overlap / R (grain-grain every
ledger line; walls and obstacle from the dumps), grains deleted and grains
lost away from the exits, the largest speed against the free-fall bound,
F_palier, wall time, and the guard's message.  A case with ``dump_contacts``
also gets the ledger with the energy stored in its contacts (its own columns
and table; the verdict stays the deck's ledger's).
"""
from __future__ import annotations

import math

import pandas as pd

from postproc.tables import fmt, fmt_pass, markdown_rows

__all__ = ["verdict", "stability_row", "stability_markdown"]


def verdict(res: dict, limits: dict) -> tuple[bool, str]:
    """(accepted, reason): the outcome is the expected one and, for a run,
    no blow-up sign (energy created, NaN, lost atoms, overlap above the limit,
    speed above speed_blowup_factor x the free-fall bound; a few
    grains squeezed out at the obstacle's edge do exceed the bound itself)."""
    expect = res["spec"].get("expect", "ok")
    st = res.get("status")
    if expect != "ok":
        ok = st == "guard_stopped"
        return ok, ("guard stopped the step as expected" if ok else f"expected the guard to stop it: {st}")
    if st != "ok":
        return False, f"run failed: {res.get('message', '')[:200]}"
    s = res.get("stability") or {}
    e, at = s.get("energy", {}), s.get("atoms", {})
    why = []
    if not e.get("finite", True) or at.get("non_finite_snapshots", 0):
        why.append("non-finite values")
    if e.get("min_dissipated_frac", 0) < -float(limits.get("energy_creation_frac", 0.01)):
        why.append(f"energy created ({e['min_dissipated_frac']:.2%} of the input)")
    if at.get("unexplained", 0) or at.get("appeared", 0):
        why.append(f"{at.get('unexplained')} grains lost away from the exits")
    if s.get("max_overlap_over_R", 0) > float(limits.get("max_overlap_over_R", 0.5)):
        why.append(f"overlap {s['max_overlap_over_R']:.3f} R above the limit")
    if (s.get("leaks") or {}).get("count", 0):
        lk = s["leaks"]
        why.append(f"{lk['count']} grains through the base/side walls (first at t = {lk.get('first_time_s', 0):.3f} s)")
    elif s.get("max_overlap_soft_walls_over_R", 0) > float(limits.get("max_wall_overlap_over_R", 1.0)):
        why.append(f"a grain centre through a wall ({s['max_overlap_soft_walls_over_R']:.2f} R)")
    fac = float(limits.get("speed_blowup_factor", 10.0))
    if s.get("max_speed_m_s", 0) > fac * s.get("speed_bound_m_s", math.inf):
        why.append(f"a grain faster than {fac:g} x the free-fall bound")
    return (not why), ("; ".join(why) if why else "stable")


def stability_row(res: dict, limits: dict) -> dict:
    """The table's row of one case's result.json."""
    s = res.get("stability") or {}
    e, at = s.get("energy", {}), s.get("atoms", {})
    ok, why = verdict(res, limits)
    summ = res.get("summary") or {}
    ov = res["spec"]["overrides"]
    return {
        "case": res["spec"]["case"], "expect": res["spec"].get("expect", "ok"), "status": res.get("status"),
        "accepted": ok, "verdict": why,
        "V_i_m_s": ov.get("cannon", {}).get("V_i"),
        "Fr": (summ.get("imposed") or {}).get("Fr"),
        "time_step_s": res.get("time_step_s") or (res.get("timestep") or {}).get("run_s"),
        "energy_input_J": e.get("input_J"), "dissipated_frac": e.get("dissipated_frac"),
        "min_dissipated_frac": e.get("min_dissipated_frac"), "ledger_window_s": e.get("t_end_s"),
        "max_overlap_over_R": s.get("max_overlap_over_R"),
        "max_overlap_gg_over_R": s.get("max_overlap_grain_grain_over_R"),
        "max_overlap_obstacle_over_R": (s.get("max_overlap_walls_over_R") or {}).get("obstacle"),
        "max_overlap_soft_walls_over_R": s.get("max_overlap_soft_walls_over_R"),
        "grains": s.get("n_grains_initial"), "deleted": at.get("deleted"),
        "leaked_through_walls": (s.get("leaks") or {}).get("count"),
        "lost_unexplained": at.get("unexplained"),
        "max_speed_m_s": s.get("max_speed_m_s"), "speed_bound_m_s": s.get("speed_bound_m_s"),
        "F_palier_N": summ.get("F_palier_N"), "wall_time_s": res.get("wall_time_s"),
        "message": res.get("message", "") if res.get("status") != "ok" else "",
        **stored_energy_columns(s.get("energy_stored")),
    }


def stored_energy_columns(es: dict | None) -> dict:
    """The row's columns of the ledger with the stored energy (a case with
    ``dump_contacts``; none otherwise, so other tables keep their columns)."""
    if not es or "error" in es:
        return {} if not es else {"stored_ledger_error": es["error"]}
    return {"stored_end_J": es["stored_J"], "adhesive_end_J": es.get("adhesive_J"),
            "dissipated_frac_with_stored": es["dissipated_frac"],
            "dissipated_frac_without_stored": es["dissipated_frac_without_stored"],
            "max_drop_frac_with_stored": es["max_drop_frac"],
            "max_drop_frac_without_stored": es["max_drop_frac_without_stored"],
            "max_abs_stored_frac": es["max_abs_stored_frac"], "feed_work_rule": es.get("feed_work_rule")}


def stability_markdown(df: pd.DataFrame) -> str:
    """The section of results/stability.md."""
    L = ["## Stability on hard cases", "",
         "Short reduced cannons (10 cm channel, r44), no deletion before the ledger ends. Energy: input = "
         "initial kinetic energy + gravity work + work of the feeding zone's constraint; dissipated = input "
         "- (translational + rotational kinetic energy), over the window before the first grain is deleted; "
         "a negative value would be energy created. Overlap / R: grain-grain every 50 steps, obstacle and "
         "walls at each dump; the soft PVC base and side walls (k1 about 1700 N/m, 15 times softer than a "
         "grain pair) are listed apart: a grain pressed into them near the obstacle keeps its walton plastic "
         "overlap delta_c while it slides on, so 0.4-0.6 R there is the law, not a blow-up (the limit there "
         "is 1 R: a centre through the wall). Lost: grains that vanished away from the exits.", ""]
    L += markdown_rows(
        ["case", "expected", "outcome", "accepted", "dt (s)", "dissipated / input",
         "min (energy created if < 0)", "max overlap / R (grain, obstacle)", "base/side walls",
         "deleted / lost / through walls", "max speed / bound (m/s)", "F_palier (N)", "wall (s)", "verdict"],
        [[r.case, r.expect, r.status, fmt_pass(r.accepted), fmt(r.time_step_s, ".3g"),
          fmt(r.dissipated_frac, ".3f"), fmt(r.min_dissipated_frac, ".4f"), fmt(r.max_overlap_over_R, ".4f"),
          fmt(r.max_overlap_soft_walls_over_R, ".3f"),
          f"{fmt(r.deleted, '.0f')} / {fmt(r.lost_unexplained, '.0f')} / {fmt(r.leaked_through_walls, '.0f')}",
          f"{fmt(r.max_speed_m_s, '.2f')} / {fmt(r.speed_bound_m_s, '.2f')}", fmt(r.F_palier_N, ".3f"),
          fmt(r.wall_time_s, ".0f"), r.verdict] for _, r in df.iterrows()])
    if "stored_end_J" in df.columns:
        L += ["", "Ledger with the energy stored in the contacts (cases with `dump_contacts`; "
              "postproc.contact_energy): stored = the work the contacts give back if unloaded to separation "
              "along the law's own path (negative: adhesive bonds, opening them takes work); dissipated = "
              "input - kinetic - stored, the feed's work by the trapezoid rule; drop = the largest decrease of "
              "the dissipated energy between two ledger lines (energy created), relative to the input.", ""]
        L += markdown_rows(
            ["case", "stored end (J)", "adhesive end (J)", "max abs stored / input",
             "dissipated / input with stored", "without", "max drop / input with stored", "without"],
            [[r.case, fmt(r.stored_end_J, "+.4g"), fmt(r.adhesive_end_J, "+.4g"), fmt(r.max_abs_stored_frac, ".3f"),
              fmt(r.dissipated_frac_with_stored, ".3f"), fmt(r.dissipated_frac_without_stored, ".3f"),
              fmt(r.max_drop_frac_with_stored, ".1e"), fmt(r.max_drop_frac_without_stored, ".1e")]
             for _, r in df.iterrows() if isinstance(r.stored_end_J, float) and math.isfinite(r.stored_end_J)])
    msgs = [(r.case, r.message) for _, r in df.iterrows() if r.message]
    if msgs:
        L += ["", "Messages:", ""] + [f"- `{c}`: `{m}`" for c, m in msgs]
    return "\n".join(L) + "\n"
