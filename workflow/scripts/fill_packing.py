#!/usr/bin/env python3
"""How dense the full flume's fill packs for a deposit friction
(``fill.friction_deg``): fills of a reservoir (by default the reduced
flume's 30 cm box, 6.5 -> 5 cm, of config/validation.yaml), cut as the
flow's, each stopped right after the gate opens.

    fill_packing.py OUT.csv --friction 30 10 5 0 [--np 2] [--workdir DIR]
        [--length 0.30 --height-upper 0.065 --height-at-gate 0.05]

Rows: fill friction (deg; 30 = the study's), grains, mass (kg), solid
fraction over the box, wall time (s).  The study fills 22 kg into its 15 L
box (solid fraction 0.587).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import pandas as pd
import yaml

from decks import scenes


def fill_params(length_m: float, height_upper_m: float, height_at_gate_m: float,
                friction_deg: float | None) -> dict:
    """Full-flume parameters of a fill-only run (the validation's rest criterion)."""
    return {"reservoir": {"length": length_m, "height_upper": height_upper_m,
                          "height_at_gate": height_at_gate_m},
            "rest": {"ke_per_mass": 0.1, "min_time": 0.25}, "flow": {"duration": 0.0005},
            "output": {"dump_every_s": 0.0, "restart_every_s": 0.0},
            "fill": {"friction_deg": friction_deg}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--friction", type=float, nargs="+", required=True, help="deposit friction (deg)")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--workdir", type=Path, default=None, help="[OUT's folder/fill_packing]")
    ap.add_argument("--length", type=float, default=0.30)
    ap.add_argument("--height-upper", type=float, default=0.065)
    ap.add_argument("--height-at-gate", type=float, default=0.05)
    a = ap.parse_args(argv)
    work = a.workdir or a.out.parent / "fill_packing"
    rows = []
    for mu in a.friction:
        run = work / f"friction_{mu:g}"
        t0 = time.time()
        scenes.run_scene("full_flume", fill_params(a.length, a.height_upper, a.height_at_gate, mu), run, np=a.np)
        f = yaml.safe_load((run / "fill.yaml").read_text())
        rows.append({"fill_friction_deg": mu, "n_grains": f["n_grains"], "mass_kg": f["mass"],
                     "solid_fraction": f["solid_fraction"], "wall_time_s": time.time() - t0})
        print(rows[-1], flush=True)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(a.out, index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
