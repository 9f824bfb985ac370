"""The cohesion test study (config/cohesion.yaml; issue 31, decision 0034): the
shear box (decks/scenes/shear_box.py) at every alpha_c x normal stress x seed,
each seed one deposit made in the box (dry, shared by every alpha_c and stress:
the atlas' slow-drag bed is made the same way), as one study record.

Ids: deposits ``coh_s<seed>_<hash>``; tests ``coh_a<alpha_c>_p<sigma_n>_s<seed>``
(pipeline.sweep.tag keeps each value exactly). Each test's settings are checked
by the scene (decks.scenes.shear_box.check_settings) before any deposit exists.
``workflow/rules/cohesion.smk`` calls :func:`load` (once per config file).
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from decks.params import ParameterError
from decks.scenes import check_params
from decks.scenes.shear_box import check_settings
from pipeline import config_paths, config_yaml, param_check
from pipeline.config_errors import ConfigError
from pipeline.sweep import deep_merge, short_hash, tag

__all__ = ["CohesionStudy", "expand", "load"]


@dataclass(frozen=True, eq=False)
class CohesionStudy:
    """The tests (``runs``) and their deposits (``samples``) by id, in the sweep's
    SAMPLES / RUNS format (scene_run runs them)."""
    config_file: str
    conf: dict
    publish_dir: str
    samples: dict
    runs: dict
    flow_thickness_m: float

    @property
    def records_dir(self) -> str:
        """Where each finished test's record is committed."""
        return f"{self.publish_dir}/cohesion/tests"

    @property
    def ids(self) -> list:
        return sorted(self.runs)


def _check_unique(values, key: str, where: str) -> None:
    seen = {}
    for i, v in enumerate(values):
        if float(v) in seen:
            raise ConfigError(where, [f"cohesion.{key}[{i}] = {v}: the same value as cohesion.{key}[{seen[float(v)]}]"])
        seen[float(v)] = i


def expand(conf: dict, config_file: str) -> CohesionStudy:
    """Every test of the study (module docstring); ConfigError naming a bad value."""
    c = conf["cohesion"]
    ranks = int(conf.get("ranks", 1))
    for key in ("alpha_c", "normal_stress_Pa", "seeds"):
        _check_unique(c[key], key, config_file)
    samples, runs = {}, {}
    test_over = c.get("shear_box") or {}
    for seed in c["seeds"]:
        dep = deep_merge(c.get("deposit") or {}, {"seed": int(seed)})
        try:
            check_params("deposit", dep)
        except ParameterError as exc:
            raise ConfigError(config_file, [f"cohesion.deposit: {exc}"]) from None
        sid = f"coh_s{int(seed)}_{short_hash(dep)}"
        samples[sid] = {"method": "shear_box", "seed": int(seed), "overrides": dep, "ranks": ranks}
        for alpha in c["alpha_c"]:
            for sigma in c["normal_stress_Pa"]:
                over = deep_merge(test_over, {"normal_stress_Pa": float(sigma), "seed": int(seed),
                                              "materials": {"pairs": {"grain-grain": {"alpha_c": float(alpha)}}}})
                try:
                    check_settings(over)
                except ParameterError as exc:
                    raise ConfigError(config_file, [f"cohesion.shear_box (alpha_c {alpha:g}, "
                                                    f"normal_stress_Pa {sigma:g}): {exc}"]) from None
                rid = f"coh_a{tag(float(alpha))}_p{tag(float(sigma))}_s{int(seed)}"
                runs[rid] = {"scene": "shear_box", "sample": sid, "alpha_c": float(alpha),
                             "normal_stress_Pa": float(sigma), "seed": int(seed), "overrides": over,
                             "reduction": {}, "ranks": ranks, "obstacle": None, "Fr": None}
    return CohesionStudy(config_file=config_file, conf=conf, publish_dir=c["publish"], samples=samples,
                         runs=runs, flow_thickness_m=float(c["flow_thickness_m"]))


@functools.lru_cache(maxsize=None)
def _load(config_file: str, schema_dir: str) -> CohesionStudy:
    from snakemake.utils import validate
    conf = config_yaml.load(config_file, "target config")     # strict: file and line of a YAML mistake
    param_check.check_keys(conf, os.path.join(schema_dir, "cohesion.schema.yaml"), config_file)
    validate(conf, os.path.join(schema_dir, "cohesion.schema.yaml"))
    config_paths.check_output_dirs({"cohesion.publish": conf["cohesion"]["publish"]}, config_file, writable=False)
    for scene, over in (("deposit", conf["cohesion"].get("deposit") or {}),
                        ("shear_box", conf["cohesion"].get("shear_box") or {})):
        bad = param_check.unknown_keys(over, param_check.known_params(scene), f"cohesion.{scene}.")
        if bad:
            raise ConfigError(config_file, bad)
    return expand(conf, config_file)


def load(config_file: str, schema_dir: str) -> CohesionStudy:
    """The cohesion study of ``config_file``, read strictly, checked and expanded; once per file."""
    return _load(str(config_file), os.path.abspath(schema_dir))


#: bumped when a test record's fields change meaning
TEST_RECORD_VERSION = 1


def test_record(run_dir, spec: dict, key: str, sample_dir, commit: str) -> dict:
    """The committed record of one finished shear test: what was run (``spec``: the
    study's run entry with its id), its reduction (postproc.shear_test), its deposit
    (sample.yaml) and provenance (provenance.json, params.yaml)."""
    import json
    from pathlib import Path

    import yaml

    from pipeline.record_keys import check_run_code
    from postproc.shear_test import reduce_shear_test
    run_dir, sample_dir = Path(run_dir), Path(sample_dir)
    test = reduce_shear_test(run_dir)
    prov = json.loads((run_dir / "provenance.json").read_text())
    p = yaml.safe_load((run_dir / "params.yaml").read_text())
    sample = yaml.safe_load((sample_dir / "sample.yaml").read_text())
    sprov = json.loads((sample_dir / "provenance.json").read_text())
    # the test and its deposit made by the checkout's code (never today's key over older numbers)
    code = check_run_code(prov, "shear_box", f"shear test {spec['run']}")
    check_run_code(sprov, "deposit", f"the deposit {spec['sample']} of shear test {spec['run']}")
    gg = p["materials"]["pairs"]["grain-grain"]
    return {
        "record_version": TEST_RECORD_VERSION, "run": spec["run"], "scene": "shear_box",
        "alpha_c": float(spec["alpha_c"]), "normal_stress_target_Pa": float(spec["normal_stress_Pa"]),
        "seed": int(spec["seed"]), "sample": spec["sample"], "overrides": spec["overrides"],
        "key": key, "code_fingerprint": code, "commit": commit,
        **{k: v for k, v in test.as_dict().items() if k != "normal_stress_target_Pa"},
        "e_n": float(gg["e_n"]), "friction_deg": float(gg["friction_deg"]),
        "d_m": 2.0 * float(p["grain"]["mean_radius"]), "rho_s_kg_m3": float(p["grain"]["density"]),
        "n_grains": int(p["derived"]["n_grains"]), "shear_speed_m_s": float(p["derived"]["shear_speed_m_s"]),
        "inertial_number": float(p["derived"]["inertial_number"]), "time_step_s": float(p["time_step"]),
        "solid_fraction": float(sample["solid_fraction_core"]), "sample_thickness_m": float(sample["thickness"]),
        "sample_wall_time_s": float(sprov["wall_time_s"]),
        "wall_time_s": float(prov["wall_time_s"]), "started_at": prov.get("started_at"),
        "finished_at": prov.get("finished_at"), "ranks": int(prov["ranks"]),
        "particle_steps_per_s": prov.get("particle_steps_per_s"), "deck_sha256": prov["deck_sha256"],
        "liggghts_version": prov["liggghts_version"], "plugin_version": prov["plugin_version"],
    }
