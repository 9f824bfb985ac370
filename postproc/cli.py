"""Command line: ``python -m postproc {summary,plot-force,plot-profiles,fit} ...``.

* ``summary RUN_DIR [-o summary.json]``: run :func:`postproc.reduce_run`, print JSON.
* ``plot-force RUN_DIR -o force.png``: raw + smoothed force with the plateau.
* ``plot-profiles RUN_DIR -o profiles.png``: profiles at D_c.
* ``fit TABLE.csv [-o cd_fr.png] [--ranges 0.32:1.6,1.6:4.4,...]``: power-law
  fits Cd = a Fr^-b per range on a CSV with columns ``Fr`` and ``Cd``.
"""

from __future__ import annotations

import argparse
import json
import sys


def _ranges(text: str):
    out = []
    for part in text.split(","):
        lo, hi = part.split(":")
        out.append((float(lo), float(hi)))
    return tuple(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m postproc", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("summary", help="reduce a run folder, print the summary as JSON")
    s.add_argument("run_dir")
    s.add_argument("-o", "--output", help="also write the JSON here")
    pf = sub.add_parser("plot-force", help="force history with the plateau")
    pf.add_argument("run_dir")
    pf.add_argument("-o", "--output", required=True)
    pp = sub.add_parser("plot-profiles", help="velocity and Phi profiles at D_c")
    pp.add_argument("run_dir")
    pp.add_argument("-o", "--output", required=True)
    ft = sub.add_parser("fit", help="power-law fits of Cd(Fr) by range")
    ft.add_argument("table", help="CSV with columns Fr, Cd")
    ft.add_argument("-o", "--output", help="log-log plot file")
    ft.add_argument("--ranges", type=_ranges, default=None,
                    help="lo:hi,lo:hi (default: the study's four ranges)")
    args = ap.parse_args(argv)

    if args.cmd == "summary":
        from .run import reduce_run
        res = reduce_run(args.run_dir)
        text = json.dumps(res, indent=2)
        if args.output:
            with open(args.output, "w") as fh:
                fh.write(text + "\n")
        print(text)
        return 0
    if args.cmd == "plot-force":
        import os
        from .dumpio import read_force_series
        from .forces import plateau_force
        from .plots import plot_force_history
        from .run import RunConfig, load_params
        cfg = RunConfig(load_params(args.run_dir))
        path = os.path.join(args.run_dir, "force.csv")
        df = read_force_series(path, timestep_s=cfg.timestep)
        t = df["time_s"].to_numpy()
        f = cfg.direction * df["fx_N"].to_numpy()
        res = plateau_force(t, f, cfg.dt_s, rel_band=cfg.rel_band,
                            plateau=None if cfg.plateau is None else tuple(cfg.plateau))
        plot_force_history(t, f, res["smoothed"], args.output,
                           (res["t_start_s"], res["t_end_s"]), res["F_palier_N"],
                           title=f"{args.run_dir} (dt_s = {cfg.dt_s} s)")
        print(args.output)
        return 0
    if args.cmd == "plot-profiles":
        from .plots import plot_profiles
        from .run import reduce_run
        res = reduce_run(args.run_dir)
        if "profiles_at_D_c" not in res:
            print("no profiles (no particle snapshot in the plateau, or no D_c)", file=sys.stderr)
            return 1
        plot_profiles(res["profiles_at_D_c"], args.output, res.get("h_m"),
                      title=f"D_c = {res['D_c_m']:.3g} m")
        print(args.output)
        return 0
    if args.cmd == "fit":
        import pandas as pd
        from .fits import STUDY_FR_RANGES, fit_by_ranges
        df = pd.read_csv(args.table)
        ranges = args.ranges or STUDY_FR_RANGES
        fits = fit_by_ranges(df["Fr"], df["Cd"], ranges)
        print(json.dumps([None if f is None else f.as_dict() for f in fits], indent=2))
        if args.output:
            from .plots import plot_cd_fr
            plot_cd_fr(df["Fr"], df["Cd"], args.output, fits)
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
