#!/usr/bin/env python3
"""Contact-law verification table (scenes.md section 5), printed and written
to results/verification_contact.csv: restitution of binary collisions
(grain-grain, grain-plane, grain-mesh face) against e_n, adhesive effective
restitution against the energy balance e_eff^2 = e^2 - a (1-e^2)^2/(1+a e^2),
and the critical time step of the reference parameters.

    python workflow/scripts/verify_contact.py [--np 2]
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from postproc.tables import write_rows
from decks.timestep import critical_time_step
from decks.verification import R_MEAN, run_binary, run_block, two_type_materials


def e_eff_adhesive(e: float, a: float) -> float:
    v2 = e * e - a * (1 - e * e) ** 2 / (1 + a * e * e)
    return math.sqrt(v2) if v2 > 0 else 0.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--np", type=int, default=2, help="MPI ranks of the dense-block check")
    ap.add_argument("--out", type=Path, default=Path("results/verification_contact.csv"))
    args = ap.parse_args(argv)
    rows = []
    ref = two_type_materials(E_wall=3.5714e5)
    dt_crit, pair = critical_time_step(ref, {"grain": (0.98 * R_MEAN, 1.02 * R_MEAN, 2500.0)})
    print(f"reference grains (R_m 2.466 mm +-2 %, E_n 1e7 Pa, e_n 0.5): dt_crit = {dt_crit:.4g} s "
          f"({pair}); study dt 1e-5 s = {1e-5 / dt_crit:.3f} dt_crit")
    with tempfile.TemporaryDirectory() as tmp:
        for target in ("grain", "plane", "mesh"):
            for e_n in (0.3, 0.5, 0.9):
                for v in (0.5, 3.0):
                    r = run_binary(Path(tmp) / f"{target}{e_n}{v}", target=target, v_impact_m_s=v,
                                   materials=two_type_materials(E_wall=3.5714e5, e_n=e_n))
                    rows.append(dict(case=f"binary {target}", e_n=e_n, alpha_c=0.0, v_m_s=v,
                                     expected=e_n, measured=r["restitution"]))
        for e_n, a in ((0.5, 0.2), (0.9, 1.0), (0.5, 0.5), (0.5, 1.0)):
            r = run_binary(Path(tmp) / f"adh{e_n}{a}", v_impact_m_s=1.0, duration_factor=6.0,
                           materials=two_type_materials(e_n=e_n, alpha_c=a))
            measured = r["restitution"] if r["gap_end_m"] > 0 else 0.0
            rows.append(dict(case="binary adhesive", e_n=e_n, alpha_c=a, v_m_s=1.0,
                             expected=e_eff_adhesive(e_n, a), measured=measured))
        s = run_block(Path(tmp) / "b1", np_ranks=1, nsteps=1000)
        p = run_block(Path(tmp) / "b2", np_ranks=args.np, processors="1 2 1" if args.np == 2 else "* * *",
                      nsteps=1000)
        rows.append(dict(case=f"dense block KE, {args.np} ranks vs 1", e_n=0.5, alpha_c=0.0, v_m_s=1.0,
                         expected=s["ke"], measured=p["ke"]))
    print(f"{'case':32s} {'e_n':>4s} {'alpha':>5s} {'v m/s':>5s} {'expected':>10s} {'measured':>10s} {'rel.err':>9s}")
    for r in rows:
        r["rel_error"] = abs(r["measured"] - r["expected"]) / r["expected"] if r["expected"] else abs(r["measured"])
        print(f"{r['case']:32s} {r['e_n']:4.2f} {r['alpha_c']:5.2f} {r['v_m_s']:5.1f} "
              f"{r['expected']:10.6g} {r['measured']:10.6g} {r['rel_error']:9.2e}")
    write_rows(args.out, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
