"""The decks of the project's configs are byte-for-byte those of the fixture.

A restructuring of ``decks/`` must not change the physics: every file that a
scene's rendering writes for LIGGGHTS (``in.deck``, the data files
``init.data`` / ``sample_placed.data`` / ``bed.data`` / ``fill.data``, the
obstacle and gate meshes) and the record beside it (``params.yaml``) is
hashed (sha256) for every sample and run of

- ``config/config.yaml`` (the default sweep) and ``config/tiny.yaml`` merged
  over it, as the Snakefile merges a ``--configfile``;
- ``config/validation.yaml`` (its runs as ``workflow/rules/validation.smk``
  expands them: ``pipeline.validation.specs.expand``, the sensitivity
  variants started from the full-size run's fill);
- ``config/atlas.yaml`` (``workflow/rules/atlas.smk``: ``pipeline.sweep.expand``
  of the atlas setting, ``atlas_*``, and of its reference size, ``atlasref_*``),

and compared with ``tests/data/deck_hashes.json``. A parameter set the scenes
refuse is recorded by its message (so a check that changes shows too).

No LIGGGHTS runs and no deposit is made: a cannon or slow drag reads a
stand-in sample, a body-centred cubic lattice of the deposit's mean radius
filling the deposit's sample box (one diameter thicker, so that it can give
h_i), written beside the deposit's rendered deck where the real
``sample.data`` would be; a sensitivity variant of the full flume reads a
stand-in ``fill.data``. Paths are relative to each config's folder, as the
pipeline's are to the checkout, so the hashes do not depend on where the
test runs.

After a deliberate change of a deck or of the physics, regenerate the fixture
on purpose and commit it with the reason::

    .venv/bin/python tests/test_decks_unchanged.py --write          # every config
    .venv/bin/python tests/test_decks_unchanged.py --write atlas    # one config's part

(``--diff DIR`` renders into DIR and keeps the files, to diff two checkouts.)
"""
from __future__ import annotations

import argparse
import contextlib
import hashlib
import importlib.util
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from decks import scenes
from pipeline import sweep
from decks.materials import ParameterError
from conftest import write_bcc_sample

ROOT = Path(__file__).resolve().parent.parent
FIXTURE = ROOT / "tests" / "data" / "deck_hashes.json"
SCHEMAS = ROOT / "workflow" / "schemas"
CONFIGS = ("config", "tiny", "validation", "atlas")


def _validation_specs():
    """The validation runs as data (validation.smk's expansion)."""
    try:
        from pipeline.validation import specs
        return specs
    except ImportError:       # before it moved out of workflow/scripts (issue 21)
        spec = importlib.util.spec_from_file_location(
            "script_validate_specs", ROOT / "workflow" / "scripts" / "validate_specs.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module


def _yaml(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def _with_schema_defaults(cfg: dict, schema: str) -> dict:
    """The config as the pipeline sees it: Snakemake's validate fills in the schema's defaults."""
    from snakemake.utils import validate
    validate(cfg, str(SCHEMAS / schema))
    return cfg


# ---------------------------------------------------------------------------
# the samples and runs of each config, as the pipeline expands them
# ---------------------------------------------------------------------------

def _sweep_jobs(cfg: dict, prefix: str = "") -> tuple[dict, dict]:
    """(samples, runs) of a sweep config under ``results/``: folder -> parameters."""
    samples, runs = sweep.expand(cfg)
    res = cfg["results"]
    out_s = {f"{res}/samples/{prefix}{sid}": s["overrides"] for sid, s in samples.items()}
    out_r = {f"{res}/runs/{prefix}{rid}": (r["scene"], r["overrides"], f"{res}/samples/{prefix}{r['sample']}")
             for rid, r in runs.items()}
    return out_s, out_r


def config_jobs(name: str) -> tuple[dict, dict, dict]:
    """(samples, runs, fills) of config ``name``: ``samples[folder] = deposit
    overrides``, ``runs[folder] = (scene, overrides, sample folder or None)``,
    ``fills[path]``: the fill.data files that runs read (stand-ins written first)."""
    base = _yaml(ROOT / "config" / "config.yaml")
    if name == "config":
        return (*_sweep_jobs(_with_schema_defaults(base, "config.schema.yaml")), {})
    if name == "tiny":
        cfg = sweep.deep_merge(base, _yaml(ROOT / "config" / "tiny.yaml"))
        return (*_sweep_jobs(_with_schema_defaults(cfg, "config.schema.yaml")), {})
    if name == "atlas":
        # workflow/rules/atlas.smk: the atlas config alone (not merged over config.yaml)
        acfg = _with_schema_defaults(_yaml(ROOT / "config" / "atlas.yaml"), "config.schema.yaml")
        ref = acfg["atlas"]["reference_size"]
        rcfg = sweep.deep_merge(acfg, ref.get("overrides", {}))
        rcfg["sweep"] = dict(acfg["sweep"], **ref["check"])
        rcfg["sweep"].pop("Fr", None)
        s1, r1 = _sweep_jobs(acfg, "atlas_")
        s2, r2 = _sweep_jobs(rcfg, "atlasref_")
        return {**s1, **s2}, {**r1, **r2}, {}
    if name == "validation":
        vc = _with_schema_defaults(_yaml(ROOT / "config" / "validation.yaml"), "validation.schema.yaml")
        vsamples, vruns = _validation_specs().expand(vc)
        work = vc.get("workdir", f"{vc['results']}/validation")
        samples = {f"{work}/samples/{s}": v["overrides"] for s, v in vsamples.items()}
        runs, fills = {}, {}
        for rid, r in vruns.items():
            ov = r["overrides"]
            if r["group"] == "flume_sensitivity" and not r["own_fill"]:
                # vrun_flume_variant: the variant reads the full-size run's fill
                fill = f"{work}/runs/flume_full/fill.data"
                ov = {**ov, "fill": {**ov.get("fill", {}), "from_data": fill}}
                fills[fill] = True
            runs[f"{work}/runs/{rid}"] = (r["scene"], ov, f"{work}/samples/{r['sample']}" if r.get("sample") else None)
        return samples, runs, fills
    raise KeyError(name)


# ---------------------------------------------------------------------------
# stand-ins for what LIGGGHTS would have made
# ---------------------------------------------------------------------------

def write_stand_in_sample(path: Path, deposit_overrides: dict) -> Path:
    """A deposit-like sample where the deposit's ``sample.data`` would be: a
    body-centred cubic lattice (solid fraction about 0.66) of the deposit's
    mean radius filling its sample box, one diameter thicker."""
    p = sweep.deep_merge(scenes.default_params("deposit"), deposit_overrides)
    r = float(p["grain"]["mean_radius"])
    L, W = float(p["sample"]["length"]), float(p["sample"]["width"])
    if p["sample"].get("thickness") is not None:
        H = float(p["sample"]["thickness"]) + 2 * r
    else:
        # a deposit given its grain count: the thickness they fill at the expected solid fraction
        from decks.samples import mean_grain_volume_m3
        H = (float(p["sample"]["n_grains"]) * mean_grain_volume_m3(r, float(p["grain"]["radius_spread"]))
             / (float(p["fill"]["solid_fraction_expected"]) * L * W)) + 2 * r
    return write_bcc_sample(path, L, W, H, r, float(p["grain"]["density"]), "stand-in sample")


def write_stand_in_fill(path: Path) -> Path:
    """A few grains as the fill.data a full-flume run would have written."""
    pos = np.array([[0.5 + 0.01 * i, 0.003, 0.1] for i in range(5)])
    return scenes.write_atoms_data(path, np.full(len(pos), 2.466e-3), 2500.0, pos,
                                   [[0.0, 2.0], [0.0, 0.25], [0.0, 0.2]], title="stand-in fill")


# ---------------------------------------------------------------------------
# rendering and hashing
# ---------------------------------------------------------------------------

def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _render(scene: str, params: dict, outdir: Path, hashes: dict, key: str) -> None:
    try:
        scenes.render_scene(scene, params, outdir)
    except ParameterError as exc:
        hashes[key] = f"refused: {exc}"
        return
    for f in sorted(outdir.rglob("*")):
        if f.is_file():
            hashes[f"{key}/{f.relative_to(outdir).as_posix()}"] = _sha(f)


@contextlib.contextmanager
def _in_dir(path: Path):
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def render_hashes(name: str, workdir: Path, keep: bool = False) -> dict:
    """``{"<folder>/<file>": sha256}`` of every file rendered for config
    ``name`` in ``workdir`` (a fresh folder); a refused set: ``"refused: ..."``.
    The runs' folders are removed once hashed unless ``keep``."""
    samples, runs, fills = config_jobs(name)
    hashes: dict = {}
    workdir.mkdir(parents=True, exist_ok=True)
    with _in_dir(workdir):
        for folder, ov in sorted(samples.items()):
            out = Path(folder)
            _render("deposit", sweep.deep_merge(scenes.default_params("deposit"), ov), out, hashes, folder)
            write_stand_in_sample(out / "sample.data", ov)

        def reads_a_fill(ov):
            return ov.get("fill", {}).get("from_data") in fills
        # the runs that read a fill after the one that would write it
        for pass_ in (False, True):
            if pass_:
                for fill in fills:
                    Path(fill).parent.mkdir(parents=True, exist_ok=True)
                    write_stand_in_fill(Path(fill))
            for folder, (scene, ov, sample) in sorted(runs.items()):
                if reads_a_fill(ov) != pass_:
                    continue
                params = sweep.deep_merge(scenes.default_params(scene), ov)
                if sample:
                    # run_scene.py --sample: the resolved path; the scenes name it from the run folder
                    params["sample"] = str((Path(sample) / "sample.data").resolve())
                _render(scene, params, Path(folder), hashes, folder)
                if not keep:
                    shutil.rmtree(folder, ignore_errors=True)
    return hashes


def generate(names=CONFIGS) -> dict:
    out = {}
    for name in names:
        with tempfile.TemporaryDirectory(prefix=f"decks_{name}_") as tmp:
            out[name] = render_hashes(name, Path(tmp))
    return out


# ---------------------------------------------------------------------------
# the test
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", CONFIGS)
def test_rendered_decks_match_the_fixture(tmp_path, name):
    want = json.loads(FIXTURE.read_text())[name]
    got = render_hashes(name, tmp_path / name)
    changed = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
    assert not changed, (f"{len(changed)} of {len(want)} rendered files differ from {FIXTURE.name} "
                         f"(a deliberate change: tests/test_decks_unchanged.py --write): "
                         + ", ".join(f"{k}: {want.get(k, '(absent)')[:16]} -> {got.get(k, '(absent)')[:16]}"
                                     for k in changed[:12]))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", action="store_true", help=f"write {FIXTURE.relative_to(ROOT)}")
    ap.add_argument("--diff", type=Path, help="render into this folder and keep the files (no fixture)")
    ap.add_argument("configs", nargs="*", default=list(CONFIGS))
    a = ap.parse_args()
    if a.diff:
        for n in a.configs:
            render_hashes(n, a.diff / n, keep=True)
        sys.exit(0)
    hashes = generate(a.configs)
    if a.write:
        old = json.loads(FIXTURE.read_text()) if FIXTURE.exists() else {}
        FIXTURE.parent.mkdir(parents=True, exist_ok=True)
        FIXTURE.write_text(json.dumps({**old, **hashes}, indent=1, sort_keys=True) + "\n")
    for n, h in hashes.items():
        print(f"{n}: {len(h)} files")
