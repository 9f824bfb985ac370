#!/usr/bin/env python3
"""Energy ledger of cohesive cannons with the energy stored in the contacts
(docs/validation.md, "Energy ledger of cohesive runs"): the stability cases'
instrumented cannon (config/validation.yaml stability.base) in a narrower
channel on a lattice stand-in sample (no deposit: minutes, not hours), at the
cohesive runs' stiffness (E_n / 10) and adhesion ratios ``--alpha``, with the
contacts dumped at the ledger lines (a stability case's ``dump_contacts``).
Prints the table of the ledger with and without the stored energy.

    python workflow/scripts/ledger_cohesive.py WORKDIR [--alpha 0 0.5 1] [--ledger-every 50]
           [--width 0.06] [--overrides JSON --tag NAME] [--np 1] [--lock /tmp/cpu.lock]
           [--config config/validation.yaml]

``--overrides``: cannon parameters over the stability base (e.g. a shorter
run for a ledger at every step), its runs named with ``--tag``.  Each run goes
to WORKDIR/[TAG_]a<alpha>_every<N>/ (result.json: stability.energy,
the deck's ledger, and stability.energy_stored, the ledger with the stored
energy); the sample to WORKDIR/sample.data.  A run with result.json is not
run again (--reduce-only reduces them again).

``--switches`` (meaningful with ``--ledger-every 1``): the change of the
tangential springs' stored energy F_s^2 / (2 k_t) made by the normal state's
switches 1 <-> 2 alone (k_t changes by k2/k1 at a fixed F_s, no work done):
summed over the contacts that switch between two consecutive dumps.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from decks import scenes
from decks.datafile import radius_by_id, read_sample
from decks.samples import bcc_lattice
from decks.materials import scene_materials
from postproc.contact_energy import pair_stiffnesses, tangential_stiffness
from postproc.dumpio import find_dump_files, iter_dump
from postproc.tables import fmt, markdown_rows
from pipeline.validation.runner import run_validation

R_M = 2.466e-3


def bcc_sample(path: Path, width_m: float, length_m: float = 0.12, height_m: float = 0.05,
               seed: int = 3) -> int:
    """A deposit stand-in: body-centred cubic lattice (solid fraction about 0.66,
    no overlap), radii uniform in 0.98-1.02 R_m; returns the grain count."""
    pos = bcc_lattice(length_m, height_m, width_m, 1.02 * R_M)
    r = np.random.default_rng(seed).uniform(0.98 * R_M, 1.02 * R_M, len(pos))
    scenes.write_atoms_data(path, r, 2500.0, pos, [[0, length_m], [0, height_m], [0, width_m]])
    return len(pos)


def case_spec(base: dict, width_m: float, alpha: float, overrides: dict | None = None) -> dict:
    """The stability run of ``alpha`` (the alpha1 case's materials) in a ``width_m`` channel."""
    ov = scenes.merge(scenes.merge(base, overrides or {}), {
        "flume": {"width": width_m},
        "materials": {"E_n_divided_by": 10.0, "pairs": {"grain-grain": {"alpha_c": alpha}}}})
    return {"group": "stability", "scene": "cannon", "case": f"ledger_a{alpha:g}", "overrides": ov,
            "expect": "ok", "dump_contacts": True}


def row(name: str, res: dict) -> list:
    e = res["stability"]["energy_stored"]
    d = res["stability"]["energy"]
    s = e["stored_parts_end_J"]
    return [name, res["stability"]["n_grains_initial"], e["n_lines"], fmt(e["input_J"], ".4f"),
            fmt(e["remaining_J"], ".4f"), fmt(e["stored_J"], "+.4f"), fmt(e["adhesive_J"], "+.4f"),
            fmt(s["pairs_tangential_J"], ".4f"), fmt(s["obstacle_J"] + s["planes_J"], ".4f"),
            fmt(e["dissipated_frac"], ".3f"), fmt(e["dissipated_frac_without_stored"], ".3f"),
            fmt(e["max_drop_frac"], ".1e"), fmt(e["max_drop_frac_rectangle_feed"], ".1e"),
            fmt(e["max_drop_frac_without_stored"], ".1e"), fmt(d["max_drop_frac"], ".1e"),
            fmt(e["max_abs_stored_frac"], ".3f")]


def tangential_switch_energy_J(run_dir: Path) -> dict:
    """The tangential springs' stored energy changed by state switches 1 <-> 2
    between consecutive contact dumps (J): ``gained`` (2 -> 1: k_t / (k2/k1)),
    ``lost`` (1 -> 2), ``switches``."""
    p = yaml.safe_load((run_dir / "params.yaml").read_text())
    m = scene_materials(p)
    radius = radius_by_id(read_sample(run_dir / "sample_placed.data"))
    cols = p["output"]["contact_columns"]
    prev, gained, lost, n = None, 0.0, 0.0, 0
    for f in find_dump_files(run_dir / "dump", "contacts"):
        (snap,) = list(iter_dump(f))
        df = pd.DataFrame({c: snap[f"c_pgl[{i + 1}]"] for i, c in enumerate(cols)})
        df["key"] = df["id1"].astype(np.int64) * 10 ** 9 + df["id2"].astype(np.int64)
        if prev is not None:
            j = df.merge(prev[["key", "state"]], on="key", suffixes=("", "_before"))
            sw = j[(j.state != j.state_before) & j.state.isin([1, 2]) & j.state_before.isin([1, 2])]
            if len(sw):
                k1, k2, k3, ks = pair_stiffnesses(m, "grain", "grain", radius[sw.id1.astype(int)],
                                                  radius[sw.id2.astype(int)])
                f2 = (sw.fsx ** 2 + sw.fsy ** 2 + sw.fsz ** 2).to_numpy()
                de = 0.5 * f2 * (1.0 / tangential_stiffness(sw.state, ks, k1, k2, k3)
                                 - 1.0 / tangential_stiffness(sw.state_before, ks, k1, k2, k3))
                gained += float(de[de > 0].sum())
                lost += float(de[de < 0].sum())
                n += len(sw)
        prev = df
    return {"gained_J": gained, "lost_J": lost, "switches": n}


HEADER = ["run", "grains", "lines", "input (J)", "KE + rot. end (J)", "stored end (J)", "adhesive end (J)",
          "tangential end (J)", "walls + obstacle end (J)", "dissipated / input, with stored",
          "without", "max drop / input, with stored", "with stored, rectangle feed work",
          "without stored", "deck's ledger", "max abs stored / input"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("workdir", type=Path)
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.0, 0.5, 1.0])
    ap.add_argument("--ledger-every", type=int, default=50)
    ap.add_argument("--width", type=float, default=0.06, help="channel width, m (the stability cases': 0.10)")
    ap.add_argument("--overrides", default="{}", help="cannon parameters (JSON) over the stability base")
    ap.add_argument("--tag", default="", help="a prefix of the run folders (with --overrides)")
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--lock", default="", help="the CPU lock file ('' for none)")
    ap.add_argument("--config", type=Path, default=Path("config/validation.yaml"))
    ap.add_argument("--reduce-only", action="store_true")
    ap.add_argument("--switches", action="store_true", help="the tangential springs' state switches (above)")
    a = ap.parse_args(argv)
    base = yaml.safe_load(a.config.read_text())["stability"]["base"]
    over = json.loads(a.overrides)
    a.workdir.mkdir(parents=True, exist_ok=True)
    sample = a.workdir / "sample.data"
    if not sample.exists():
        print(f"{sample}: {bcc_sample(sample, a.width)} grains")
    rows = []
    for alpha in a.alpha:
        name = f"{a.tag + '_' if a.tag else ''}a{alpha:g}_every{a.ledger_every}"
        out = a.workdir / name
        rpath = out / "result.json"
        if a.reduce_only or not rpath.exists():
            code, res = run_validation(case_spec(base, a.width, alpha, over), out, sample=sample, np=a.np, lock=a.lock,
                                       instrument=True, ledger_every=a.ledger_every, reduce_only=a.reduce_only)
            rpath.write_text(json.dumps(res, indent=1, default=float))
            if code:
                print(f"{name}: {res['status']}: {res['message'][:300]}")
                continue
        res = json.loads(rpath.read_text())
        rows.append(row(name, res))
        if a.switches:
            sw = tangential_switch_energy_J(out)
            e_in = res["stability"]["energy_stored"]["input_J"]
            print(f"{name}: tangential state switches 1 <-> 2: {sw['switches']}, stored energy gained "
                  f"{sw['gained_J']:.4g} J ({sw['gained_J'] / e_in:.3g} of the input), lost {sw['lost_J']:.4g} J "
                  f"({sw['lost_J'] / e_in:.3g})")
    print("\n".join(markdown_rows(HEADER, rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
