"""Variants of the full-size flume (config full_flume.sensitivity, each
started from the full run's fill unless it changes the fill) against their
base: how much the discharge and the obstacle force depend on what each
variant changes.

Each variant is compared with the first base of which it is a one-change
comparison (an archived earlier full run for a variant run from its fill),
else with the first one, its differences noted. Rows: variant, quantity,
unit, base value, variant value, rel_diff, base (its result.json).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pandas as pd
import yaml

from postproc.validation.checks import centre_mass_flux, compare_row
from postproc.tables import fmt, markdown_rows

from .variants import changed_keys, flat_keys

__all__ = ["flume_measures", "differs_from_base", "sensitivity_rows", "base_run", "pick_base",
           "sensitivity_markdown"]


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


def differs_from_base(base_params: dict, base_fill_sha256: str | None, variant_params: dict,
                      overrides: dict, base_overrides: dict) -> list[str]:
    """What a variant's params.yaml changes beyond what its ``overrides``
    change from the ``base_overrides`` (its spec's and the base's), and
    whether it started from the base's fill: a variant run before the base was
    redone (its fill, or a default it took, being another) is not a one-change
    comparison.  Returns readable differences, [] when there are none."""
    mine = set(changed_keys(overrides, base_overrides))
    # a null is an absent key: a default added since the base ran, and off
    b, v = (flat_keys(p) for p in (base_params, variant_params))
    b, v = ({k: x for k, x in d.items() if x is not None} for d in (b, v))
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


def base_run(path: Path) -> dict:
    """A base run: its result, params.yaml and fill.data sha256."""
    fill = path.parent / "fill.data"
    return {"path": path, "res": json.loads(path.read_text()),
            "params": yaml.safe_load((path.parent / "params.yaml").read_text()),
            "fill_sha": hashlib.sha256(fill.read_bytes()).hexdigest() if fill.is_file() else None}


def pick_base(bases: list[dict], variant: dict, variant_params: dict | None) -> tuple[dict, list[str]]:
    """The first base of which ``variant`` is a one-change comparison (see
    :func:`differs_from_base`), else the first base with what differs."""
    first = None
    for b in bases:
        mm = [] if variant_params is None else differs_from_base(
            b["params"], b["fill_sha"], variant_params, (variant.get("spec") or {}).get("overrides", {}),
            (b["res"].get("spec") or {}).get("overrides", {}))
        if not mm:
            return b, mm
        first = first or (b, mm)
    return first


def sensitivity_markdown(df: pd.DataFrame, base_label: str = "") -> str:
    """The section of results/flume_sensitivity.md."""
    lines = ["## Full-size flume: sensitivity of the discharge", "",
             "Each variant changes one thing and starts from the full-size run's fill "
             "(`fill.from_data`), except a variant that changes the fill itself: it deposits its own. "
             "Rel. diff against the variant's base: the full-size run, or the earlier (archived) one "
             "it was run from. Departures that test a cause, not tuned values.", "",
             ]
    if base_label:
        lines += [f"Base: {base_label}.", ""]
    bases = df.groupby("variant", sort=False)["base"].first() if "base" in df else {}
    for name, what in df.groupby("variant", sort=False)["note"].first().items():
        lines.append(f"- `{name}`: `{what}`" + (f", against `{bases[name]}`" if name in bases else ""))
    lines += [""] + markdown_rows(
        ["variant", "quantity", "base", "variant", "rel. diff"],
        [[r.variant, f"{r.quantity} [{r.unit}]", fmt(r.reference), fmt(r.ours), fmt(r.rel_diff, "+.1%")]
         for _, r in df.iterrows()])
    return "\n".join(lines) + "\n"
