#!/usr/bin/env python3
"""Variants of the full-size flume (config full_flume.sensitivity, each
started from the full run's fill unless it changes the fill) against the full run itself: how much the
discharge and the obstacle force depend on what each variant changes.

    validate_flume_sensitivity.py OUT.csv --md OUT.md --base FULL.json --variants V.json...

Rows: variant, quantity, unit, base (the full run), variant value, rel_diff.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import pandas as pd  # noqa: E402

import yaml  # noqa: E402

from postproc.compare import centre_mass_flux, compare_row  # noqa: E402


def flume_measures(res: dict, rho_kg_m3: float, width_m: float) -> dict:
    """The discharge and force measures of one full-flume result.json (SI);
    grain density and channel width of the run."""
    s = res.get("summary") or {}
    a15 = (res.get("at_D_o") or {}).get("0.15") or {}
    hg = res.get("hydrograph") or {}
    rd = res.get("reservoir_discharge") or {}
    q = centre_mass_flux(a15, rho_kg_m3, width_m)
    # the experiments' stations (experiments_flow.csv), where the profile targets are
    stations = {}
    for D, v in sorted((res.get("at_D_o") or {}).items(), key=lambda kv: float(kv[0])):
        if D == "0.15":
            continue                      # the rows "at D_o = 15 cm" above
        cm = f"{100 * float(D):g}"
        stations[(f"thickness at D_o = {cm} cm", "m")] = v.get("h_m")
        stations[(f"wall velocity at D_o = {cm} cm", "m/s")] = v.get("U_wall_m_s")
    fill = res.get("fill") or {}
    return {
        ("fill mass after the excess removal", "kg"): fill.get("mass"),
        ("F_palier", "N"): s.get("F_palier_N"),
        ("peak of the smoothed force", "N"): hg.get("peak_N"),
        ("force duration (>= 10 % of the peak)", "s"): hg.get("duration_s"),
        ("reservoir half empty at", "s"): rd.get("t_half_empty_s"),
        ("h at D_o = 15 cm", "m"): a15.get("h_m"),
        ("U at D_o = 15 cm", "m/s"): a15.get("U_m_s"),
        ("Phi at D_o = 15 cm", "-"): a15.get("Phi"),
        ("mass flux at D_o = 15 cm", "kg/s"): q,
        ("peak mass flux across D_o = 15 cm (whole width)", "kg/s"): rd.get("peak_mass_flux_at_section_kg_s"),
        ("Cd centre", "-"): s.get("Cd"),
        ("D_c", "m"): s.get("D_c_m"),
        **stations,
    }


#: params.yaml entries a variant does not have to share with the base
_OWN = ("derived", "deck_sha256", "time_step_info", "fill.from_data")


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


def differs_from_base(base_params: dict, base_fill_sha256: str | None, variant_params: dict,
                      overrides: dict, base_overrides: dict) -> list[str]:
    """What a variant's params.yaml changes beyond what its ``overrides``
    change from the ``base_overrides`` (its spec's and the base's), and
    whether it started from the base's fill: a variant run before the base was
    redone (its fill, or a default it took, being another) is not a one-change
    comparison.  Returns readable differences, [] when there are none."""
    bo = _flat(base_overrides)
    mine = {k for k, x in _flat(overrides).items() if bo.get(k, "(absent)") != x}
    b, v = _flat(base_params), _flat(variant_params)
    out = []
    for key in sorted(set(b) | set(v)):
        if key in mine or key.startswith(_OWN):
            continue
        if b.get(key, "(absent)") != v.get(key, "(absent)"):
            out.append(f"{key}: base {b.get(key, '(absent)')}, variant {v.get(key, '(absent)')}")
    src = (variant_params.get("derived") or {}).get("fill_from_sha256")
    if base_fill_sha256 and src and src != base_fill_sha256:
        out.append("started from another fill than the base's (fill.data sha256 differs)")
    return out


def sensitivity_rows(base: dict, variants: list[dict], rho_kg_m3: float, width_m: float,
                     mismatch: dict | None = None) -> list[dict]:
    """Rows of each variant against the base; ``mismatch[run]``: its
    :func:`differs_from_base` list, written into the note when not empty."""
    mb = flume_measures(base, rho_kg_m3, width_m)
    rows = []
    for v in variants:
        name = v.get("run", "?")
        if v.get("status") != "ok":
            rows.append({"variant": name, **compare_row("run", None, None, None, "",
                                                        f"{v.get('status')}: {v.get('message', '')[:200]}")})
            continue
        over = dict((v.get("spec") or {}).get("overrides", {}))
        base_over = (base.get("spec") or {}).get("overrides", {})
        fill = {k: x for k, x in (over.pop("fill", None) or {}).items() if k != "from_data"}  # set by the rule
        changed = {k: x for k, x in over.items() if x != base_over.get(k)}
        what = json.dumps({**changed, **({"fill": fill} if fill else {})}, sort_keys=True)
        also = (mismatch or {}).get(name) or []
        if also:
            what += "; NOT a one-change comparison, it also differs from the base in: " + "; ".join(also)
        for (q, unit), val in flume_measures(v, rho_kg_m3, width_m).items():
            rows.append({"variant": name, **compare_row(q, mb[(q, unit)], val, None, "the full-size run",
                                                        what, unit)})
    return rows


def md(df: pd.DataFrame, base_label: str = "") -> str:
    lines = ["## Full-size flume: sensitivity of the discharge", "",
             "Each variant changes one thing and starts from the full-size run's fill "
             "(`fill.from_data`), except a variant that changes the fill itself: it deposits its own. "
             "Rel. diff against the full-size run. Departures that test a cause, not tuned values.", "",
             ]
    if base_label:
        lines += [f"Base: {base_label}.", ""]
    for name, what in df.groupby("variant", sort=False)["note"].first().items():
        lines.append(f"- `{name}`: `{what}`")
    lines += ["", "| variant | quantity | full-size run | variant | rel. diff |", "|---|---|---|---|---|"]
    for _, r in df.iterrows():
        def f(x):
            return "–" if x is None or pd.isna(x) else f"{x:.4g}"
        rd = "–" if pd.isna(r.rel_diff) else f"{r.rel_diff:+.1%}"
        lines.append(f"| {r.variant} | {r.quantity} [{r.unit}] | {f(r.reference)} | {f(r.ours)} | {rd} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--base", type=Path, required=True)
    ap.add_argument("--variants", type=Path, nargs="*", default=[])
    a = ap.parse_args(argv)
    base = json.loads(a.base.read_text())
    variants = [json.loads(p.read_text()) for p in a.variants]
    p = yaml.safe_load((a.base.parent / "params.yaml").read_text())      # the base run's own values
    fill = a.base.parent / "fill.data"
    fill_sha = hashlib.sha256(fill.read_bytes()).hexdigest() if fill.is_file() else None
    mismatch = {}
    for path, v in zip(a.variants, variants):
        vp = path.parent / "params.yaml"
        if vp.is_file():
            mismatch[v.get("run", "?")] = differs_from_base(
                p, fill_sha, yaml.safe_load(vp.read_text()), (v.get("spec") or {}).get("overrides", {}),
                (base.get("spec") or {}).get("overrides", {}))
    df = pd.DataFrame(sensitivity_rows(base, variants, float(p["grain"]["density"]), float(p["flume"]["width"]),
                                       mismatch))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    a.md.write_text(md(df, f"`{a.base}`, deck sha256 `{p.get('deck_sha256', '?')}`"))
    print(df[["variant", "quantity", "reference", "ours", "rel_diff"]].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
