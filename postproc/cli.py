"""Command line: ``python -m postproc {summary,plot-force,plot-profiles,fit,cd} ...``.

* ``summary RUN_DIR [-o summary.json]``: run :func:`postproc.reduce_run`, print JSON.
* ``plot-force RUN_DIR -o force.png``: raw + smoothed force with the plateau.
* ``plot-profiles RUN_DIR -o profiles.png``: profiles at D_c.
* ``fit TABLE.csv [-o cd_fr.png] [--ranges 0.32:1.6,1.6:4.4,...]``: power-law
  fits Cd = a Fr^-b per range on a CSV with columns ``Fr`` and ``Cd``.
* ``cd --Fr FR --alpha-c A [--obstacle r44|<a studies' obstacle>] [--atlas data/cd_atlas_fits.csv]
  [--json] [--level 0.95] [--h H_m --U U_m_s --phi PHI [--width W_m --height H_m]
  [--rho 2500]]``: Cd with its prediction interval from the atlas fits
  (:func:`postproc.atlas.predict`), and the force with ``--h --U --phi``; an
  obstacle of the parametric studies (``--obstacles data/cd_obstacles.csv``) gets
  the atlas' Cd times its measured shape ratio (:func:`postproc.atlas.predict_obstacle`).
  Fr = U / sqrt(9.81 h) when ``--Fr`` is not given. Exit status 2 out of the
  atlas' domain, for a missing atlas file or bad arguments.
  ``--model-band [--choices data/cohesive_choices.csv]`` includes the
  model-choice band (:mod:`postproc.atlas.model_band`): a bound, not a standard
  deviation, so it is added linearly in ln Cd to the interval's half-width,
  ln half-width = ln half-width (seeds and fit) + ln(1 + band_rel). Without
  it, at alpha_c > 0 and with the choices table there, the text says how large
  the band left out is.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

#: The atlas fits file, relative to the current directory or else the repository root.
DEFAULT_ATLAS = "data/cd_atlas_fits.csv"
#: The parametric studies' table (other obstacles than the atlas' own).
DEFAULT_OBSTACLES = "data/cd_obstacles.csv"
#: The cohesive choices table (the model-choice band), looked up as DEFAULT_ATLAS is.
DEFAULT_CHOICES = "data/cohesive_choices.csv"
#: Both methods at the same Fr (config/method_overlap.yaml), looked up as DEFAULT_ATLAS is.
DEFAULT_OVERLAP = "data/method_overlap/overlap.csv"
#: The slow drag's force against travel on long beds (make slow-drag-plateau).
DEFAULT_PLATEAU = "data/slow_drag/plateau_windows.csv"
#: The atlas' domain in dimensionless numbers (make atlas: postproc.atlas.domain).
DEFAULT_DOMAIN = "data/atlas/domain.csv"
#: The cohesion test's calibration c(alpha_c) (make cohesion: postproc.cohesion.calibration_table).
DEFAULT_COHESION = "data/cohesion.csv"
#: The slow drag at other bed depths (make slow-drag-bed: postproc.atlas.bed).
DEFAULT_BED = "data/slow_drag_bed.csv"

#: each published table the look-up reads: (required columns, key: one row per value)
TABLES = {
    "fits": (("obstacle", "alpha_c", "range", "method", "Fr_lo", "Fr_hi", "a", "b"), ("obstacle", "alpha_c", "range")),
    "points": (("obstacle", "method", "alpha_c", "Fr", "n_seeds", "Cd", "Cd_sd"), ("obstacle", "method", "alpha_c", "Fr")),
    "obstacles": (("obstacle", "alpha_c", "Fr", "Cd"), ("obstacle", "alpha_c", "Fr")),
    "choices": (("choice", "method", "Fr", "alpha_c"), ("choice", "method", "Fr", "alpha_c")),
    "overlap": (("method", "Fr", "alpha_c", "Cd"), ("method", "Fr", "alpha_c")),
    "plateau": (("run", "alpha_c", "window_m", "F_N"), ("run", "window_m")),
    "cohesion": (("alpha_c", "c_eq_Pa", "c_eq_over_rho_g_h", "c_eq_over_rho_g_h_lo", "c_eq_over_rho_g_h_hi",
                  "flow_thickness_m"), ("alpha_c",)),
    "bed": (("h_o_over_h_e", "Fr", "alpha_c", "n_seeds", "Cd", "Cd_sd", "Cd_S_max", "Cd_S_max_sd", "runs"),
            ("h_o_over_h_e", "Fr", "alpha_c")),
    "domain": (("obstacle", "method", "h_over_d_min", "h_over_d_max", "l_o_over_d_min", "l_o_over_d_max",
                "h_o_over_h_e_min", "h_o_over_h_e_max", "blockage_min", "blockage_max"), ("obstacle", "method")),
}


def read_published(path, kind: str):
    """A published table, checked against its manifest and for its columns and
    duplicate rows (postproc.data_manifest.read_table); DataIntegrityError otherwise."""
    from .data_manifest import read_table
    required, key = TABLES[kind]
    return read_table(path, required, key)


def _ranges(text: str):
    out = []
    for part in text.split(","):
        lo, hi = part.split(":")
        out.append((float(lo), float(hi)))
    return tuple(out)


def _number(name: str, lo: float, hi: float = math.inf, lo_open: bool = True,
            hi_open: bool = True, unit: str = ""):
    """argparse type: a float in the interval, else an error naming it and the range."""
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    rng = f"{left}{lo:g}, {hi:g}{right}".replace("inf", "infinity")

    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}")
        ok = (math.isfinite(v) and (v > lo if lo_open else v >= lo)
              and (v < hi if hi_open else v <= hi))
        if not ok:
            raise argparse.ArgumentTypeError(f"{name} must be in {rng}{unit}, got {text}")
        return v
    return conv


def find_atlas(path: str, root: Path | None = None) -> Path | None:
    """``path`` as given (relative to the current directory), else, when relative,
    under the repository root (the parent of the postproc package), else under the
    installed copy of the published tables (``<prefix>/share/granular-cd``: a plain
    ``pip install`` of the project, pyproject.toml's data-files); None if none."""
    p = Path(path)
    if p.is_file():
        return p
    if not p.is_absolute():
        here = Path(__file__).resolve()
        # <prefix>/lib/pythonX.Y/site-packages/postproc/cli.py -> <prefix>
        bases = [root or here.parent.parent, Path(sys.prefix) / "share" / "granular-cd"]
        if len(here.parents) > 4:
            bases.insert(1, here.parents[4] / "share" / "granular-cd")
        for base in bases:
            q = base / p
            if q.is_file():
                return q
    return None


def build_parser():
    """(the command line's parser, its ``cd`` subparser); the Python look-up
    (:func:`postproc.lookup.drag_coefficient`) reads its defaults and checks from it too."""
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
    cd = sub.add_parser("cd", help="Cd(Fr, alpha_c) with its prediction interval from the "
                                   "atlas (and the force with --h --U --phi)")
    cd.add_argument("--Fr", type=_number("Fr", 0), help="Froude number of the imposed flow")
    cd.add_argument("--alpha-c", dest="alpha_c", default=None,
                    type=_number("alpha_c", 0, lo_open=False),
                    help="adhesion ratio of the contact law (0 = dry); or give the cohesion as measured:")
    cd.add_argument("--cohesion-Pa", dest="cohesion_Pa", default=None, type=_number("cohesion-Pa", 0, lo_open=False),
                    help="the material's cohesion c (Pa, e.g. a shear-cell test's Mohr-Coulomb intercept), with "
                         "--h and --phi: the cohesion number c / (rho phi g h) matched with the equivalent "
                         "cohesion c_eq / (rho_b g h) of data/cohesion.csv (make cohesion) to give alpha_c, "
                         "the calibration's interval carried into Cd's")
    cd.add_argument("--cohesion-number", dest="cohesion_number", default=None,
                    type=_number("cohesion-number", 0, lo_open=False),
                    help="the cohesion number c / (rho_b g h) itself, mapped as --cohesion-Pa")
    cd.add_argument("--cohesion", default=DEFAULT_COHESION,
                    help=f"the cohesion calibration (default {DEFAULT_COHESION}, here or in the repository)")
    cd.add_argument("--obstacle", default="r44",
                    help="the atlas' obstacle (r44), or one of the parametric studies' "
                         f"({DEFAULT_OBSTACLES}: the atlas' Cd times its shape ratio)")
    cd.add_argument("--obstacles", default=DEFAULT_OBSTACLES,
                    help=f"the parametric studies' table (default {DEFAULT_OBSTACLES})")
    cd.add_argument("--method", choices=("slow_drag", "cannon"), default=None,
                    help="the method whose Fr ranges answer (default: the cannon from Fr 1.6 on, "
                         "the slow drag below); at Fr 1.6 both were computed")
    cd.add_argument("--overlap", default=DEFAULT_OVERLAP,
                    help=f"both methods at the same Fr (default {DEFAULT_OVERLAP}, here or in the "
                         "repository): inside it the answer also gives the other method's Cd")
    cd.add_argument("--area", choices=("min", "max"), default="min",
                    help="the reference area of Cd: min, S_o = l_o min(h_o, h_e) (the experiments' "
                         "and the atlas' own, default), or max, l_o max(h_o, h_e) (the cannon "
                         "chapter's); they differ where the obstacle stands out of the flow (the "
                         "slow drag's 3 cm bed on the 4 cm obstacle); the force is the same")
    cd.add_argument("--atlas", default=DEFAULT_ATLAS,
                    help=f"fits CSV (default {DEFAULT_ATLAS}, here or in the repository)")
    cd.add_argument("--flow", choices=("imposed", "measured"), default="imposed",
                    help="whose Fr and Cd: imposed (default: the flow the scene imposes, the atlas' labels, "
                         "both methods), or measured, the flow measured at D_c upstream of the obstacle (the "
                         "study's convention; the cannon's only: Cd_measured against Fr_measured)")
    cd.add_argument("--between", choices=("points", "fits"), default="points",
                    help="where Cd between computed points comes from: points (default), the interpolant "
                         "through the computed seed means (data/cd_atlas.csv beside the fits: exact at a "
                         "computed point; postproc.atlas.interpolant), or fits, the power laws Cd = a Fr^-b "
                         "(the published summary)")
    cd.add_argument("--json", action="store_true", help="print one JSON object")
    cd.add_argument("--level", type=_number("level", 0, 1), default=0.95,
                    help="prediction-interval level (default 0.95)")
    cd.add_argument("--extra-rel-sd", dest="extra_rel_sd", default=0.0,
                    type=_number("extra-rel-sd", 0, lo_open=False),
                    help="extra model-choice band, relative sd added in quadrature")
    cd.add_argument("--model-band", dest="model_band", action="store_true",
                    help="include the model-choice band of the cohesive choices table (--choices): "
                         "a bound, not an sd, added linearly in ln Cd to the interval's "
                         "half-width: ln half-width = ln half-width (seeds and fit) + "
                         "ln(1 + band_rel); the force's interval follows")
    cd.add_argument("--choices", default=DEFAULT_CHOICES,
                    help=f"the cohesive choices table (default {DEFAULT_CHOICES}, here or in "
                         "the repository; made by snakemake cohesive_choices)")
    cd.add_argument("--h", type=_number("h", 0, unit=" m"), help="flow thickness (m)")
    cd.add_argument("--U", type=_number("U", 0, unit=" m/s"), help="mean velocity (m/s)")
    cd.add_argument("--phi", type=_number("Phi", 0, 0.74, hi_open=False),
                    help="mean solid fraction")
    cd.add_argument("--width", type=_number("width", 0, unit=" m"),
                    help="obstacle width l_o (m; default the obstacle's own): for the atlas' obstacle, another "
                         "width is the parametric width study's obstacle of that width, or one between two "
                         "computed widths (postproc.atlas.sizes); refused outside the study")
    cd.add_argument("--height", type=_number("height", 0, unit=" m"),
                    help="obstacle height h_o (m), as --width along the height study")
    cd.add_argument("--rho", type=_number("rho", 0, unit=" kg/m^3"), default=2500.0,
                    help="grain density (kg/m^3, default 2500)")
    cd.add_argument("--d", type=_number("d", 0, unit=" m"), default=None,
                    help="the grains' mean diameter (m): checks h/d and l_o/d against the atlas' domain")
    cd.add_argument("--channel-width", dest="channel_width", type=_number("channel-width", 0, unit=" m"),
                    default=None, help="the channel's width W (m): checks the blockage l_o/W")
    cd.add_argument("--extrapolate", action="store_true",
                    help="answer outside the computed domain (h/d, l_o/d, h_o/h_e, l_o/W, the obstacle's "
                         "size), with a warning and the interval's ln half-width times 1 + 2 sum "
                         "|ln(x / x_edge)| (postproc.atlas.domain.widening)")
    cd.add_argument("--domain", default=DEFAULT_DOMAIN,
                    help=f"the atlas' domain table (default {DEFAULT_DOMAIN})")
    cd.add_argument("--bed", default=DEFAULT_BED,
                    help="the slow drag at other bed depths (default %(default)s, here or in the repository): "
                         "a slow-drag answer whose h_o / h_e (the obstacle's height over --h) is not the atlas' "
                         "bed's is the atlas' Cd times the bed ratio measured there (postproc.atlas.bed)")
    return ap, cd


def main(argv=None) -> int:
    try:
        return _main(argv)
    except BrokenPipeError:
        # the reader left (cd ... | head): no traceback; stdout to nowhere so that its flush at exit is quiet
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


def _main(argv=None) -> int:
    ap, cd = build_parser()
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
    if args.cmd == "cd":
        return _cmd_cd(args, cd)
    return 2


class Refusal(Exception):
    """The look-up cannot answer (out of the domain, a missing or damaged table):
    the command line prints it and exits 2; the Python look-up raises it."""


def resolve_froude(args, error) -> tuple[float, str]:
    """(Fr, where it comes from) of the ``cd`` arguments; ``error(message)`` for
    arguments that do not go together (argparse's error, or a raise)."""
    from .dimensionless import froude
    if args.U is not None and args.h is not None:
        fr_uh = froude(args.U, args.h)
        if args.Fr is None:
            fr, fr_source = fr_uh, "U / sqrt(g h)"
        elif abs(args.Fr / fr_uh - 1) > 0.01:
            error(f"--Fr {args.Fr:g} disagrees with --U {args.U:g} and --h {args.h:g} "
                  f"(U / sqrt(9.81 h) = {fr_uh:.4g}) by more than 1 %")
        else:
            fr, fr_source = args.Fr, "given (U / sqrt(g h) agrees within 1 %)"
    elif args.Fr is not None:
        fr, fr_source = args.Fr, "given"
    else:
        error("give --Fr, or both --U and --h")
    return fr, fr_source


def cohesion_number(args, error) -> float | None:
    """The cohesion number c / (rho_b g h) the ``cd`` arguments give (None: --alpha-c);
    ``error(message)`` for arguments that do not go together."""
    given = [k for k in ("alpha_c", "cohesion_Pa", "cohesion_number") if getattr(args, k) is not None]
    if len(given) != 1:
        error("give one of --alpha-c, --cohesion-Pa (with --h and --phi) or --cohesion-number"
              + (f" (given: {', '.join('--' + k.replace('_', '-') for k in given)})" if given else ""))
    if args.cohesion_number is not None:
        return float(args.cohesion_number)
    if args.cohesion_Pa is not None:
        if args.h is None or args.phi is None:
            error("--cohesion-Pa needs the flow's --h (m) and --phi: the cohesion number is c / (rho phi g h)")
        return float(args.cohesion_Pa) / (args.rho * args.phi * 9.81 * args.h)
    return None


def alpha_from_cohesion(args, number: float) -> dict:
    """alpha_c (with lo, hi) whose calibrated cohesion number is ``number``
    (postproc.cohesion.alpha_for_cohesion over data/cohesion.csv's equivalent
    cohesion c_eq / (rho_b g h) at the atlas' flow stress and its 95 % bounds), or
    :class:`Refusal` (no calibration, outside it)."""
    from .cohesion import OutsideCalibration, alpha_for_cohesion
    from .data_manifest import DataIntegrityError
    path = find_atlas(args.cohesion)
    if path is None:
        raise Refusal(f"error: cohesion calibration {args.cohesion} not found (looked in the current directory "
                      "and in the repository root): a measured cohesion needs it; make it with `make cohesion` "
                      "(or give --alpha-c)")
    try:
        cal = read_published(path, "cohesion")
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None
    try:
        a, lo, hi = alpha_for_cohesion(cal["alpha_c"], cal["c_eq_over_rho_g_h"], cal["c_eq_over_rho_g_h_lo"],
                                       cal["c_eq_over_rho_g_h_hi"], number)
    except OutsideCalibration:
        n = cal["c_eq_over_rho_g_h"]
        raise Refusal(f"out of the calibration: the cohesion number c / (rho_b g h) = {number:.4g} is outside the "
                      f"calibrated {n.min():.4g}-{n.max():.4g} (alpha_c {cal['alpha_c'].min():g}-"
                      f"{cal['alpha_c'].max():g}): nothing was computed there ({path})") from None
    except ValueError as e:
        raise Refusal(f"out of the calibration: the cohesion number c / (rho_b g h) = {number:.4g}: {e} "
                      f"({path})") from None
    return {"cohesion_number": number, "alpha_c": a, "alpha_c_lo": lo, "alpha_c_hi": hi,
            "calibration": str(path), "flow_thickness_m": float(cal["flow_thickness_m"].iloc[0])}


def answer_for_cohesion(args, fr: float, fr_source: str, error):
    """:func:`answer` for the cohesion the arguments give: at --alpha-c, or at the alpha_c
    a measured cohesion maps to, the interval then the envelope of the answers at that
    alpha_c and at its calibration bounds (the mapping's uncertainty carried into Cd's)."""
    number = cohesion_number(args, error)
    if number is None:
        return answer(args, fr, fr_source)
    cal = alpha_from_cohesion(args, number)
    out = None
    for key in ("alpha_c", "alpha_c_lo", "alpha_c_hi"):
        sub = argparse.Namespace(**{**vars(args), "alpha_c": cal[key]})
        res = answer(sub, fr, fr_source)
        if out is None:
            out = res
            p = res[0]
        else:
            p["lo"], p["hi"] = min(p["lo"], res[0]["lo"]), max(p["hi"], res[0]["hi"])
    p["cohesion"] = cal
    p["cohesion_note"] = (f"alpha_c {cal['alpha_c']:.3g} ({cal['alpha_c_lo']:.3g}-{cal['alpha_c_hi']:.3g}) from the "
                          f"cohesion number c / (rho_b g h) = {number:.4g} through {cal['calibration']} (the "
                          f"shear tests' 95 % interval of the equivalent cohesion c_eq); Cd's interval is the "
                          f"envelope over that range")
    return out


def _cmd_cd(args, parser) -> int:
    """The ``cd`` subcommand (see the module docstring)."""
    fr, fr_source = resolve_froude(args, parser.error)
    flow = [args.h, args.U, args.phi]
    want_force = all(v is not None for v in flow)
    if args.phi is not None and not want_force and args.cohesion_Pa is None:
        parser.error("the force needs --h, --U and --phi together")
    try:
        p, fits, table, band_note = answer_for_cohesion(args, fr, fr_source, parser.error)
    except Refusal as e:
        print(e, file=sys.stderr)
        return 2
    return _print_cd(args, p, fits, table, band_note, want_force, fr_source)


def answer(args, fr: float, fr_source: str):
    """The look-up's answer to the ``cd`` arguments at ``fr``: (the prediction, with its
    notes; the fits table; the studies' obstacle row or None; the model-band note),
    or :class:`Refusal` saying why there is none."""
    from .atlas import OutOfDomain, area_convention_factor, predict_obstacle
    from .data_manifest import DataIntegrityError, data_version
    path = find_atlas(args.atlas)
    if path is None:
        raise Refusal(f"error: atlas fits file {args.atlas} not found (looked in the current "
                      "directory and in the repository root); build it with the atlas step")
    choices_path = find_atlas(args.choices)
    if args.model_band and choices_path is None:
        raise Refusal(f"error: cohesive choices table {args.choices} not found (looked in the current "
                      "directory and in the repository root): --model-band needs it; make it with "
                      "`snakemake cohesive_choices` (`make cohesive-choices`)")
    measured = args.flow == "measured"
    method = args.method
    if measured:
        if args.method == "slow_drag":
            raise Refusal("out of the atlas' domain: --flow measured: the slow drag has no upstream flow to "
                          "measure (the obstacle moves through a bed at rest): its Fr and Cd are the imposed ones")
        if args.obstacle != "r44":
            raise Refusal(f"out of the atlas' domain: --flow measured with obstacle = {args.obstacle!r}: the "
                          "parametric studies' shape ratios are of the imposed flow; ask it with --flow imposed")
        # the measured flow's fits beside the imposed ones (data/cd_atlas_fits_measured.csv)
        mpath = path.resolve().parent / "cd_atlas_fits_measured.csv"
        if not mpath.is_file():
            raise Refusal(f"error: --flow measured needs {mpath.name} beside {args.atlas} (make atlas writes it)")
        method = "cannon"
    try:
        fits = read_published(mpath if measured else path, "fits")
        choices = read_published(choices_path, "choices") if choices_path is not None else None
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None
    # the computed points beside the fits (data/cd_atlas.csv for data/cd_atlas_fits.csv)
    points, between_note = None, None
    if args.between == "points":
        ppath = path.resolve().parent / "cd_atlas.csv"
        if ppath.is_file():
            try:
                points = read_published(ppath, "points")
            except DataIntegrityError as e:
                raise Refusal(f"error: {e}") from None
            if measured:
                points = _measured_points(points, ppath)
        else:
            between_note = (f"no table of the computed points (cd_atlas.csv) beside {args.atlas}: "
                            "Cd from the power laws (as --between fits)")
    table, obstacle, size_note = None, args.obstacle, None
    try:
        sized = _sized_obstacle(args, fits, measured)
        if sized is not None:
            obstacle, table, size_note = sized["obstacle"], sized["table"], sized["text"]
        if obstacle in set(fits["obstacle"].astype(str)):
            p = _predict_own(args, fits, fr, obstacle, method, points)
        else:
            tpath = find_atlas(args.obstacles)
            if tpath is None and table is None:
                known = ", ".join(sorted(map(str, fits["obstacle"].unique())))
                raise OutOfDomain(f"obstacle = {obstacle!r} is not in the atlas (computed: {known}) "
                                  f"and the parametric studies' table {args.obstacles} is not there")
            if args.method == "slow_drag":
                raise OutOfDomain(f"obstacle = {obstacle!r}: its shape ratio was measured by the "
                                  "cannon only; the slow drag takes no ratio it did not measure")
            table = read_published(tpath, "obstacles") if table is None else table
            p = predict_obstacle(fits, table, fr, args.alpha_c, obstacle, level=args.level,
                                 extra_rel_sd=args.extra_rel_sd, points=points)
        if size_note:
            p["size_note"] = size_note
        if points is not None:
            note = _plateau_note(p, points)
            if note:
                p["plateau_note"] = note
    except OutOfDomain as e:
        raise Refusal(f"out of the atlas' domain: {e}") from None
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None
    except (ValueError, KeyError, TypeError) as e:
        # a table that passed its checks but not the look-up's (a hand-made one): no traceback
        raise Refusal(f"error: atlas fits file {args.atlas}: {e}") from None
    p["Fr_source"] = fr_source
    p["flow"] = args.flow
    p["area"] = args.area
    if between_note:
        p["between_note"] = between_note
    p["data_version"] = data_version(path.resolve().parent) if path.resolve().parent.name == "data" else "unversioned"
    if not measured and table is None:
        p = _on_bed(args, p, fits, path)
    if args.area != "min":
        try:
            # moved to the asked bed by the bed ratio: the conventions' factor of that bed
            k = area_convention_factor(fits, p, args.area,
                                       h_e_m=args.h if p.get("bed_ratio") is not None else None)
        except ValueError as e:
            raise Refusal(f"error: atlas fits file {args.atlas}: --area {args.area}: {e}") from None
        p.update(Cd=p["Cd"] * k, lo=p["lo"] * k, hi=p["hi"] * k, a=p["a"] * k, area_factor=k)
    try:
        other = None if measured or p["obstacle"] != "r44" else _other_method(p, args, fits)
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None
    if other is not None:
        p["other_method"] = other
    travel = _travel_note(p)
    if travel is not None:
        p["travel_note"] = travel
    band_note = None
    if args.model_band:
        try:
            p = _with_model_band(p, choices)
        except ValueError as e:
            raise Refusal(f"error: cohesive choices table {args.choices}: {e}") from None
    elif args.alpha_c > 0 and choices_path is not None:
        band_note = _band_left_out(p, choices)
    _check_domain(args, p, fits, table, path)
    return p, fits, table, band_note


def _predict_own(args, fits, fr: float, obstacle: str, method, points) -> dict:
    """The atlas' own obstacle at ``fr``; under --extrapolate, an Fr beyond the computed
    points (of ``method``, or of both methods) answers with the answer at the nearer
    computed Fr carried along its local power law, Cd (Fr / Fr_edge)^-b, and marks the
    Fr as outside (``fr_outside``) for the domain check's warning and widening. Any
    other OutOfDomain stands."""
    from .atlas import OutOfDomain, predict
    from .atlas.interpolant import fr_spans
    kw = dict(level=args.level, extra_rel_sd=args.extra_rel_sd, method=method, points=points)
    try:
        return predict(fits, fr, args.alpha_c, obstacle, **kw)
    except OutOfDomain as e:
        spans = fr_spans(points, obstacle, method) if points is not None else {}
        if not spans or not (math.isfinite(fr) and fr > 0):
            raise
        lo, hi = min(s[0] for s in spans.values()), max(s[1] for s in spans.values())
        if lo <= fr <= hi:             # Fr is inside: something else is outside
            own = points[points["obstacle"].astype(str) == obstacle]["alpha_c"].astype(float)
            if args.extrapolate and not own.min() - 1e-9 <= args.alpha_c <= own.max() + 1e-9:
                raise OutOfDomain(f"{e}; --extrapolate carries Fr and the flow's and obstacle's sizes past "
                                  "the computed domain, never alpha_c (Cd rises steeply with it over the "
                                  "computed range and no rule bounds it beyond)") from None
            raise
        if not args.extrapolate:
            raise OutOfDomain(f"{e}; --extrapolate answers anyway, with a warning and a widened interval") from None
    edge = lo if fr < lo else hi
    p = predict(fits, edge, args.alpha_c, obstacle, **kw)
    k = (fr / edge) ** -p["b"]         # along the local power law: its a unchanged
    p.update(Cd=p["Cd"] * k, lo=p["lo"] * k, hi=p["hi"] * k, Fr=fr,
             fr_outside={"number": "Fr", "value": fr, "lo": lo, "hi": hi, "factor": fr / edge},
             interpolation=(f"Fr {fr:.4g} beyond the computed {edge:g}: the answer at Fr {edge:g} carried along "
                            f"its local power law Cd ~ Fr^{-p['b']:+.4g}; " + p["interpolation"]))
    return p


def _sized_obstacle(args, fits, measured: bool) -> dict | None:
    """For the atlas' own obstacle asked with another --width / --height: the computed
    obstacle of that size, or one made between two computed sizes of the width or
    height study (postproc.atlas.sizes), never r44's Cd on another area; None when the
    sizes are r44's (or not given), or under --extrapolate when no study holds them (the
    domain check then widens r44's answer). OutOfDomain otherwise."""
    if args.obstacle != "r44" or (args.width is None and args.height is None):
        return None
    from .atlas import OutOfDomain
    from .atlas.sizes import SIZE_MATCH_REL, obstacle_for_size
    own = fits[fits["obstacle"].astype(str) == "r44"]
    w0, h0 = float(own["obstacle_width_m"].dropna().iloc[0]), float(own["obstacle_height_m"].dropna().iloc[0])
    w = args.width if args.width is not None else w0
    h = args.height if args.height is not None else h0
    if abs(w / w0 - 1) <= SIZE_MATCH_REL and abs(h / h0 - 1) <= SIZE_MATCH_REL:
        return None
    if measured:
        raise OutOfDomain(f"--flow measured with l_o = {w:g} m, h_o = {h:g} m: the parametric studies' obstacles "
                          "are of the imposed flow; ask it with --flow imposed")
    tpath = find_atlas(args.obstacles)
    if tpath is None:
        raise OutOfDomain(f"l_o = {w:g} m, h_o = {h:g} m is not r44's size ({w0:g} x {h0:g} m) and the "
                          f"parametric studies' table {args.obstacles} is not there")
    try:
        return obstacle_for_size(read_published(tpath, "obstacles"), w, h)
    except OutOfDomain as e:
        if args.extrapolate:
            return None
        raise OutOfDomain(f"{e}; --extrapolate answers anyway with r44's Cd on this size, with a warning and "
                          "a widened interval") from None


def _plateau_note(p: dict, points) -> str | None:
    """What the flags of the computed points the answer rests on say (a plateau of few
    smoothing windows: postproc.atlas.flag_short_plateaus), None when none is flagged."""
    if "flag" not in points.columns or "Fr_nodes" not in p:
        return None
    import numpy as np
    rows = points[(points["method"] == p["method"]) & (points["obstacle"].astype(str) == "r44")
                  & points["alpha_c"].astype(float).apply(lambda a: any(abs(a - b) < 1e-9 for b in p["alpha_nodes"]))
                  & np.isin(points["Fr"].astype(float).round(9), np.round(p["Fr_nodes"], 9))]
    flagged = rows[rows["flag"].fillna("").astype(str) != ""]
    if flagged.empty:
        return None
    return "; ".join(f"the computed point Fr {r.Fr:g}, alpha_c {r.alpha_c:g}: {r.flag}" for r in flagged.itertuples())


def _measured_points(points, path):
    """The atlas' points of the flow measured at D_c: Fr_measured, Cd_measured and its
    sd as Fr, Cd, Cd_sd (the cannon's rows; a slow drag has none)."""
    need = ("Fr_measured", "Cd_measured", "Cd_measured_sd")
    missing = [c for c in need if c not in points.columns]
    if missing:
        raise Refusal(f"error: {path}: no column {', '.join(missing)}: --flow measured needs the atlas "
                      "rebuilt (make atlas)")
    out = points.drop(columns=["Fr", "Cd", "Cd_sd"]).rename(
        columns={"Fr_measured": "Fr", "Cd_measured": "Cd", "Cd_measured_sd": "Cd_sd"})
    return out[out["Cd"].notna() & out["Fr"].notna()].reset_index(drop=True)


def _obstacle_size(args, p: dict, fits, table) -> tuple[float, float]:
    """(l_o, h_o) in m of the obstacle the answer is for: the atlas' or the studies' own."""
    g = p.get("geometry")
    if table is not None and g:
        return float(g["width_m"]), float(g["height_m"])
    rows = fits[fits["obstacle"].astype(str) == args.obstacle]
    return float(rows["obstacle_width_m"].dropna().iloc[0]), float(rows["obstacle_height_m"].dropna().iloc[0])


def _domain_table(args, fits_path: Path):
    """The domain of these fits: the table beside them (data/atlas/domain.csv for
    data/cd_atlas_fits.csv), or --domain's; None when there is none."""
    from .data_manifest import DataIntegrityError
    path = fits_path.parent / "atlas" / "domain.csv" if args.domain == DEFAULT_DOMAIN else find_atlas(args.domain)
    if path is None or not path.is_file():
        return None
    try:
        return read_published(path, "domain")
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None


def _on_bed(args, p: dict, fits, fits_path: Path) -> dict:
    """A slow-drag answer for the atlas' obstacle on a bed the atlas did not run
    (h_o / --h outside its bed's, TOLERANCE_REL allowed): the atlas' Cd times the bed
    study's ratio (postproc.atlas.bed); ``p`` unchanged otherwise. Without the bed
    study's table the domain check refuses that depth, and says where the table comes from."""
    from .atlas import OutOfDomain
    from .atlas.bed import apply_bed_ratio, bed_depths
    from .atlas.domain import TOLERANCE_REL
    from .data_manifest import DataIntegrityError
    if p["method"] != "slow_drag" or p["obstacle"] != "r44" or args.h is None:
        return p
    dom = _domain_table(args, fits_path)
    rows = None if dom is None else dom[(dom["obstacle"] == "r44") & (dom["method"] == "slow_drag")]
    if rows is None or rows.empty:
        return p
    x = _obstacle_size(args, p, fits, None)[1] / float(args.h)
    lo, hi = float(rows["h_o_over_h_e_min"].min()), float(rows["h_o_over_h_e_max"].max())
    if lo * (1 - TOLERANCE_REL) <= x <= hi * (1 + TOLERANCE_REL):
        return p
    bpath = find_atlas(args.bed)
    if bpath is None:
        return dict(p, bed_note=f"the bed study's table {args.bed} (make slow-drag-bed) gives the slow drag at "
                                "other bed depths; it is not there")
    try:
        bed = read_published(bpath, "bed")
        out = apply_bed_ratio(p, bed, x, area="min", level=args.level)   # Cd on S_o's min: --area converts after
        xs, _ = bed_depths(bed)
    except DataIntegrityError as e:
        raise Refusal(f"error: {e}") from None
    except OutOfDomain as e:
        raise Refusal(f"out of the atlas' domain: {e}") from None
    out["bed_depths"] = (float(xs.min()), float(xs.max()))
    return out


def _check_domain(args, p: dict, fits, table, fits_path: Path) -> None:
    """The query's numbers against the atlas' domain (postproc.atlas.domain): Refusal
    naming every number outside, or, under --extrapolate, a warning and the interval
    widened; what could not be checked is said (p['domain'])."""
    import math

    import pandas as pd
    from .atlas.domain import GEOMETRY, check_query, describe, query_numbers, widening
    try:
        l_o, h_o = _obstacle_size(args, p, fits, table)
    except (KeyError, IndexError, ValueError):
        raise Refusal(f"error: the atlas gives no size for obstacle {args.obstacle}") from None
    dom = _domain_table(args, fits_path)
    methods = p["method"].split("/")
    rows = dom[(dom["obstacle"] == "r44") & dom["method"].isin(methods)] if dom is not None else None
    if rows is None or rows.empty:
        # no domain table for these fits: the obstacle's own size is still checked
        rows = pd.DataFrame([{f"{k}_{e}": v for k in ("h_over_d", "l_o_over_d", "h_o_over_h_e", "blockage")
                              for e, v in (("min", 0.0), ("max", math.inf))}])
        no_table = f"no domain table beside {args.atlas}: h/d, l_o/d, h_o/h_e and l_o/W not checked"
    else:
        no_table = None
    row = rows.iloc[0].copy()
    for k in ("h_over_d", "l_o_over_d", "h_o_over_h_e", "blockage"):
        row[f"{k}_min"], row[f"{k}_max"] = rows[f"{k}_min"].min(), rows[f"{k}_max"].max()
    if p.get("bed_ratio") is not None:
        # the slow drag moved to another bed by the bed study's ratio: its depths are computed
        row["h_o_over_h_e_min"], row["h_o_over_h_e_max"] = p["bed_depths"]
    if table is not None and no_table is None:
        # a studies' obstacle ran in the cannon's reference flow (h_i, d, W of r44's cannon rows)
        h_ref = float(row["h_o_m"]) / float(row["h_o_over_h_e_min"])
        for k, v in (("l_o_over_d", l_o / float(row["d_m"])), ("h_o_over_h_e", h_o / h_ref),
                     ("blockage", l_o / float(row["W_m"]))):
            row[f"{k}_min"] = row[f"{k}_max"] = v
    numbers = query_numbers(h_m=args.h, d_m=args.d, width_m=l_o, height_m=h_o, channel_width_m=args.channel_width)
    outside = check_query(row, numbers)
    if p.get("ratio_outside"):
        outside.append(p["ratio_outside"])             # another obstacle's shape ratio, outside its measured Fr
    if p.get("fr_outside"):
        outside.append(p["fr_outside"])                # the atlas' own Fr, carried past its computed points
    if p.get("bed_outside"):
        outside.append(p["bed_outside"])               # the bed ratio, carried past the bed study's Fr
    for name, asked, own in (("l_o_m", args.width, l_o), ("h_o_m", args.height, h_o)):
        if asked is not None and abs(asked / own - 1) > 0.01:
            outside.append({"number": name, "value": float(asked), "lo": own, "hi": own, "factor": asked / own})
            numbers[name] = float(asked)
    unchecked = [k for k in ("h_over_d", "l_o_over_d", "h_o_over_h_e", "blockage") if k not in numbers]
    note = ("checked: " + (", ".join(f"{k} = {v:.3g}" for k, v in numbers.items()) or "nothing")
            + ("; not checked: " + ", ".join(unchecked) + " (give --h, --d, --channel-width)" if unchecked else ""))
    if no_table:
        note = no_table + ("; the obstacle's size checked" if any(k in numbers for k in GEOMETRY) else "")
    p["domain"] = {"checked": sorted(numbers), "outside": outside, "note": note}
    if not outside:
        return
    text = describe(outside)
    sizes = [o for o in outside if o["number"] in GEOMETRY]
    hint = (f"; the parametric studies' obstacles ({args.obstacles}: cd --obstacle NAME) hold other widths and "
            "heights" if sizes else "")
    if p.get("bed_note") and any(o["number"] == "h_o_over_h_e" for o in outside):
        hint += f"; {p['bed_note']}"
    if not args.extrapolate:
        raise Refusal(f"out of the atlas' domain: {text}{hint}; --extrapolate answers anyway, with a warning "
                      "and a widened interval")
    k = widening(outside)
    cd, lo, hi = p["Cd"], p["lo"], p["hi"]
    p.update(lo=cd * math.exp(-k * math.log(cd / lo)), hi=cd * math.exp(k * math.log(hi / cd)),
             extrapolated=f"EXTRAPOLATED, nothing was computed here: {text}; the interval's ln half-width "
                          f"is {k:.3g} times the computed one's (1 + 2 sum |ln(x / x_edge)|)")


def _print_cd(args, p, fits, table, band_note, want_force, fr_source) -> int:
    """Print the answer (text or --json) with the force when asked; 2 when the force cannot be had."""
    import pandas as pd
    from .atlas import force
    f = None
    if want_force:
        rows = fits[fits["obstacle"].astype(str) == args.obstacle]
        if table is not None:
            # the studies' obstacle: its own size, shape and area rule
            g = p["geometry"]
            rows = pd.DataFrame([{"obstacle_width_m": g["width_m"], "obstacle_height_m": g["height_m"],
                                  "area_rule": g["area_rule"]}])
        geom = {}
        for key, col in (("width", "obstacle_width_m"), ("height", "obstacle_height_m")):
            v = getattr(args, key)
            if v is None and col in rows.columns:
                vals = rows[col].dropna()
                v = float(vals.iloc[0]) if len(vals) else None
            if v is None:
                print(f"error: the atlas gives no {col} for {args.obstacle}: give --{key}",
                      file=sys.stderr)
                return 2
            geom[key] = v
        rules = rows["area_rule"].dropna() if "area_rule" in rows.columns else []
        rule = ";".join(sorted(set(";".join(map(str, rules)).split(";")) - {""})) or "min"
        if args.area == "max":          # Cd was converted: the force takes the same S_o
            rule = rule.replace("min(h_o, h_e)", "max(h_o, h_e)") if "(" in rule else "max"
        try:
            f = force(p, args.h, args.U, args.phi, geom["width"], geom["height"],
                      rho_kg_m3=args.rho, area_rule=rule,
                      shape=(p.get("geometry") or {}).get("shape") or "flat")
        except ValueError as e:
            print(f"error: force: {e}", file=sys.stderr)
            return 2
    if args.json:
        out = dict(p)
        if f is not None:
            out.update(f)
        print(json.dumps(out, indent=2))
        return 0
    pct = f"{100 * args.level:g} %"
    print(f"Cd = {p['Cd']:.4g}   ({pct} prediction interval {p['lo']:.4g} .. {p['hi']:.4g})")
    print(f"  at {p['obstacle']}, alpha_c = {p['alpha_c']:g}, Fr = {p['Fr']:.4g} ({fr_source}) of the "
          f"{p['flow']} flow, method {p['method']}; data version {p['data_version']}")
    if p.get("cohesion_note"):
        print(f"  cohesion: {p['cohesion_note']}")
    if args.area != "min":
        print(f"  S_o = l_o max(h_o, h_e): Cd of the atlas' l_o min(h_o, h_e) times {p['area_factor']:.4g}")
    if args.model_band and p["model_band_rel"] == 0:
        print(f"  model-choice band included: none here ({p['model_band_rule']})")
    elif args.model_band:
        where = ("" if p["model_band_Fr_measured_at"] is None else
                 f", {p['model_band_choice']} measured at Fr {p['model_band_Fr_measured_at']:g}, "
                 f"alpha_c {p['model_band_alpha_c_measured_at']:g}")
        print(f"  model-choice band included: ±{100 * p['model_band_rel']:.3g} %{where}; added "
              f"linearly in ln Cd to the half-width (seeds and fit alone: "
              f"{p['lo_seed_fit']:.4g} .. {p['hi_seed_fit']:.4g})")
        print(f"  band rule: {p['model_band_rule']}")
    elif band_note:
        print(f"  {band_note}")
    summary = " (the power law that summarises the points; not the answer's source)" \
        if p.get("between") == "points" else ""
    for u in p["fits_used"]:
        print(f"  fit{summary}: range {u['range']} ({u['method']}, {u['Fr_lo']:g} <= Fr <= "
              f"{u['Fr_hi']:g}) at alpha_c {u['alpha_c']:g}: Cd = {u['a']:.4g} {power_law_text(u['b'])}"
              f"  (n = {u['n']}, weight {u['weight']:.3g}, evaluated at Fr {u['at_Fr']:.4g})")
    print(f"  local power law used: Cd = {p['a']:.4g} {power_law_text(p['b'])}")
    print(f"  interpolation: {p['interpolation']}")
    if p.get("between_note"):
        print(f"  note: {p['between_note']}")
    if p.get("size_note"):
        print(f"  size: {p['size_note']}")
    if p.get("plateau_note"):
        print(f"  note: {p['plateau_note']}")
    if p.get("extrapolated"):
        print(f"  WARNING: {p['extrapolated']}")
    if p.get("domain"):
        print(f"  domain: {p['domain']['note']}")
    if p.get("Fr_assumption"):
        print(f"  note: {p['Fr_assumption']}")
    if p.get("travel_note"):
        print(f"  note: {p['travel_note']}")
    if p.get("other_method"):
        o = p["other_method"]
        print(f"  this Fr is computed by both methods: the answer is the {p['method']}'s ({o['why_default']})")
        print(f"    {p['method']}: {o['physics_answer']}")
        ask = (f"ask it with --method {o['method']}" if o["in_atlas"] else
               f"the atlas' {o['method']} does not reach Fr {p['Fr']:g}: the overlap study's value only")
        print(f"    {o['method']}: Cd = {o['Cd']:.4g} ± {o['Cd_sem']:.2g} (standard error; {o['source']}): "
              f"{o['physics']}; {ask}")
    if f is not None:
        print(f"F = {f['F_N']:.4g} N   ({pct} interval {f['F_lo_N']:.4g} .. {f['F_hi_N']:.4g} N)")
        print(f"  F = 0.5 rho Phi U^2 S_o Cd: rho = {f['rho_kg_m3']:g} kg/m^3, Phi = "
              f"{f['Phi']:g}, U = {f['U_m_s']:g} m/s, h = {f['h_m']:g} m, S_o = "
              f"{f['S_o_m2']:.4g} m^2 ({f['area_formula']}, l_o = {f['width_m']:g} m, "
              f"h_o = {f['height_m']:g} m)")
    return 0


def _travel_note(p: dict) -> str | None:
    """For a slow-drag answer: what its Cd is (the mean over the published window of
    travel) and how much a longer travel raises it (the plateau study), when known."""
    if "slow_drag" not in p["method"]:
        return None
    path = find_atlas(DEFAULT_PLATEAU)
    if path is None:
        return None
    from .atlas.travel import travel_factor
    from .data_manifest import DataIntegrityError
    try:
        t = travel_factor(read_published(path, "plateau"), p["alpha_c"])
    except DataIntegrityError as e:
        return f"the plateau study's table is not usable ({e})"
    except (ValueError, KeyError):
        return None
    if t is None:
        return None
    return (f"the slow drag's Cd is the mean force over 20-27 cm of travel in the reference's 45 cm mould "
            f"(decision 0032); on a 90 cm bed the force over 45-70 cm is {t['factor_min']:.3g}-"
            f"{t['factor_max']:.3g} times it at alpha_c {t['alpha_c_measured']:g} ({DEFAULT_PLATEAU})")


def _other_method(p: dict, args, fits) -> dict | None:
    """The other method's Cd at this Fr when the overlap table has it (no --method asked,
    the atlas' own obstacle and S_o convention), with what each method stands for."""
    if args.method is not None or args.obstacle != "r44" or args.area != "min" or "/" in p["method"]:
        return None
    path = find_atlas(args.overlap)
    if path is None:
        return None
    from .atlas.overlap import PHYSICS, default_method, overlap_value
    other = "slow_drag" if p["method"] == "cannon" else "cannon"
    from .data_manifest import DataIntegrityError
    try:
        v = overlap_value(read_published(path, "overlap"), other, p["Fr"], p["alpha_c"])
    except DataIntegrityError:
        raise                                   # a damaged published table is refused, not skipped
    except (ValueError, KeyError):
        return None
    if v is None:
        return None
    v["physics_answer"] = PHYSICS[p["method"]]
    # whether the atlas itself answers for the other method at this Fr (its ranges)
    try:
        from .atlas import predict
        predict(fits, p["Fr"], p["alpha_c"], args.obstacle, method=other)
        v["in_atlas"] = True
    except ValueError:
        v["in_atlas"] = False
    v["why_default"] = (f"the study's split: the cannon at Fr >= 1.6, the slow drag below; here "
                        f"{default_method(p['Fr'])}")
    return v


def _with_model_band(p: dict, choices) -> dict:
    """The prediction with its interval widened by the model-choice band
    (:func:`postproc.atlas.widen_interval`); ValueError from the table."""
    from .atlas import band_for_prediction, band_table, widen_interval
    return widen_interval(p, band_for_prediction(band_table(choices), p))


def _band_left_out(p: dict, choices) -> str:
    """The one line saying the model-choice band is not included, and its size."""
    from .atlas import band_for_prediction, band_table
    try:
        band = band_for_prediction(band_table(choices), p)
    except ValueError as e:
        return f"model-choice band not included (--model-band): none here ({e})"
    if band["band_rel"] == 0:
        return "model-choice band: none here (no open choice changes a dry run)"
    return f"model-choice band not included (--model-band): ±{100 * band['band_rel']:.3g} %"


def power_law_text(b: float) -> str:
    """``Fr^-b`` written with b's sign: Fr^-0.64, or Fr^+0.05 when b < 0 (not Fr^--0.05)."""
    return f"Fr^-{b:.4g}" if b >= 0 else f"Fr^+{-b:.4g}"


if __name__ == "__main__":
    sys.exit(main())
