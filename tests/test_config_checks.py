"""Every input checked before the first job: the configs' schemas
(workflow/schemas/) and the scenes' own parameter sets and checks
(pipeline/param_check.py), through Snakemake's dry run (no LIGGGHTS run)."""
import copy
import json
from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config, validate

from pipeline import param_check, sweep
from pipeline import atlas_runs
from pipeline.validation import specs
from conftest import snakemake_dry

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = ROOT / "workflow" / "schemas"
SCHEMA_NOTE = "may not be validated correctly"


def _load(name):
    return yaml.safe_load((ROOT / "config" / name).read_text())


def _set(cfg: dict, path: str, value) -> dict:
    """A copy of ``cfg`` with the "/"-separated ``path`` set (list items by index)."""
    cfg = copy.deepcopy(cfg)
    cur = cfg
    parts = path.split("/")
    for p in parts[:-1]:
        cur = cur[int(p)] if isinstance(cur, list) else cur.setdefault(p, {})
    if isinstance(cur, list):
        cur[int(parts[-1])] = value
    else:
        cur[parts[-1]] = value
    return cfg


def _refused(out: str, results: Path):
    """Nothing was run, nor planned: the DAG was never built."""
    assert "Job stats" not in out and "Building DAG of jobs" not in out, out[-3000:]
    assert not results.exists()


# ----------------------------------------------------------- the sweep config

# (change of config/config.yaml, expected message): one of each class of mistake
BAD_SWEEP = {
    # unknown keys, at each level, with the nearest known one
    "top level": ({"ransk": 2}, "ransk = 2: unknown key (did you mean ranks?)"),
    "sweep": ({"sweep/seed": [3]}, "sweep.seed = [3]: unknown key (did you mean seeds?)"),
    "obstacle": ({"sweep/obstacles": [{"name": "r44", "screen": None, "widht": 0.05}]},
                 "sweep.obstacles[0].widht = 0.05: unknown key (did you mean width?)"),
    "samples method": ({"samples/canon": {}}, "samples.canon = {}: unknown key (did you mean cannon?)"),
    "samples key": ({"samples/cannon/sampel": {"length": 0.3}},
                    'samples.cannon.sampel = {"length": 0.3}: unknown key (did you mean sample?)'),
    "samples sub-key": ({"samples/cannon/sample/lenght": 0.3},
                        "samples.cannon.sample.lenght = 0.3: unknown key (did you mean length?)"),
    "scene_defaults scene": ({"scene_defaults/canon": {}},
                             "scene_defaults.canon = {}: unknown key (did you mean cannon?)"),
    "scene_defaults section": ({"scene_defaults/cannon/canon": {"feed_length": 0.45}},
                               "scene_defaults.cannon.canon = "),
    "scene_defaults key": ({"scene_defaults/cannon/cannon/feed_lenght": 0.45},
                           "scene_defaults.cannon.cannon.feed_lenght = 0.45: unknown key (did you mean feed_length?)"),
    "materials pair": ({"scene_defaults/cannon/materials": {"pairs": {"grain-grain": {"en": 0.4}}}},
                       "scene_defaults.cannon.materials.pairs.grain-grain.en = 0.4: unknown key (did you mean e_n?)"),
    "common": ({"scene_defaults/common/obstacle": {"width": 0.03}},
               'scene_defaults.common.obstacle = {"width": 0.03}: unknown key'),
    "reduction": ({"reduction/fit_range": [[1.6, 4.4]]},
                  "reduction.fit_range = [[1.6, 4.4]]: unknown key (did you mean fit_ranges?)"),
    "reduction.postproc": ({"reduction/postproc/dt": 0.025},
                           "reduction.postproc.dt = 0.025: unknown key (did you mean dt_s?)"),
    # wrong types
    "type, schema": ({"ranks": "two"}, "'two' is not of type 'integer'"),
    "type, a section given a value": ({"scene_defaults/cannon/cannon": 0.45},
                                      "scene_defaults.cannon.cannon = 0.45: must be a mapping"),
    "type, a value given a mapping": ({"scene_defaults/cannon/time_step_fraction": {"value": 0.2}},
                                      "scene_defaults.cannon.time_step_fraction = "),
    "type, not a number": ({"scene_defaults/cannon/cannon/feed_length": "long"},
                           "scene_defaults.cannon.cannon.feed_length = 'long': not a number"),
    # out of range: the scenes' own checks, named by the config key
    "e_n above 1": ({"scene_defaults/cannon/materials": {"pairs": {"grain-grain": {"e_n": 1.5}}}},
                    "scene_defaults.cannon.materials.pairs.grain-grain.e_n = 1.5, allowed <= 1"),
    "Phi_i": ({"scene_defaults/cannon/cannon/Phi_i": 0.9}, "scene_defaults.cannon.cannon.Phi_i = 0.9, allowed <= 0.74"),
    "deposit sample": ({"samples/cannon/sample/thickness": 0.005},
                       "samples.cannon.sample.thickness = 0.005 m: smaller than two grain diameters"),
    "time step": ({"scene_defaults/cannon/time_step_fraction": 0.6},
                  "scene_defaults.cannon.time_step_fraction: time step"),
    "obstacle in the channel": ({"sweep/obstacles": [{"name": "big", "screen": None, "width": 0.19, "height": 0.04, "z_centre": 0.05}]},
                                "sweep.obstacles[0].z_centre = 0.05 m: the obstacle does not fit between the walls"),
    "screen and width": ({"sweep/obstacles": [{"name": "x", "screen": "r44", "width": 0.05}]},
                         "sweep.obstacles[0].width = 0.05 conflicts with obstacle.screen = 'r44' (which sets width = 0.04)"),
    # the cohesive-run switches (decision 0030): their allowed values, and what they need
    "cohesive start": ({"scene_defaults/cannon/cannon/cohesive_start": "warm"},
                       "scene_defaults.cannon.cannon.cohesive_start = 'warm': allowed 'fresh', 'relaxed'"),
    "relaxed start with the feed exclusion": ({"scene_defaults/cannon/cannon/cohesive_start": "relaxed"},
                                              "scene_defaults.cannon.cannon.cohesive_start = 'relaxed' needs "
                                              "cannon.feed_exclusion: false"),
    "feed adhesion": ({"scene_defaults/cannon/cannon/feed_adhesion": "no"},
                      "scene_defaults.cannon.cannon.feed_adhesion = 'no': must be true or false"),
    "slow-drag bed adhesion": ({"sweep/Fr": [0.8], "scene_defaults/slow_drag/bed_adhesion": "wet"},
                               "scene_defaults.slow_drag.bed_adhesion = 'wet': allowed 'dry', 'settled'"),
    "set by the sweep": ({"scene_defaults/cannon/cannon/V_i": 3.0},
                         "scene_defaults.cannon.cannon.V_i = 3.0: set by sweep.Fr"),
    "slow-drag bed in its mould": ({"sweep/Fr": [0.8], "scene_defaults/slow_drag/mould": {"length": 0.3}},
                                   "samples.slow_drag.sample.length = 0.45 m: the slow drag's bed does not fit its mould"),
    # the sweep itself
    "empty alpha_c": ({"sweep/alpha_c": []}, "[] should be non-empty"),
    "empty Fr": ({"sweep/Fr": []}, "[] should be non-empty"),
    "empty Fr_by_method": ({"sweep/Fr_by_method": {"cannon": []}}, "sweep: no run (Fr_by_method gives no Fr)"),
    "a screen's name on another obstacle": ({"sweep/obstacles": [{"name": "r44", "width": 0.06, "height": 0.04}]},
                                            'sweep.obstacles[0].name = "r44" is the screen r44 (flat 0.04 x 0.04 m)'),
    "duplicate obstacles": ({"sweep/obstacles": [{"name": "r44", "screen": "r44"}, {"name": "r44", "screen": "r33"}]},
                            'sweep.obstacles[1].name = "r44": also the name of sweep.obstacles[0]'),
    "cannon below its range": ({"sweep/Fr_by_method": {"cannon": [1.2, 2.4]}},
                               "sweep.Fr_by_method.cannon[0] = 1.2: below sweep.fr_cannon_min = 1.6"),
    "slow drag above its range": ({"sweep/Fr_by_method": {"slow_drag": [0.8, 2.0]}},
                                  "sweep.Fr_by_method.slow_drag[1] = 2: above sweep.fr_cannon_min = 1.6"),
    "Fr beyond the schema": ({"sweep/Fr": [25.0]}, "25.0 is greater than the maximum of 20"),
    "alpha_c < 0": ({"sweep/alpha_c": [-0.5]}, "-0.5 is less than the minimum of 0"),
}


@pytest.mark.parametrize("change,message", BAD_SWEEP.values(), ids=list(BAD_SWEEP))
def test_a_bad_sweep_config_stops_the_dry_run(tmp_path, change, message):
    cfg = _load("config.yaml")
    for path, value in change.items():
        cfg = _set(cfg, path, value)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(cfg))
    results = tmp_path / "results"
    rc, out = snakemake_dry("--configfile", str(f), "--config", f"results={results}")
    assert rc != 0
    assert message in out, out[-3000:]
    _refused(out, results)


def test_every_problem_is_listed_at_once(tmp_path):
    cfg = _set(_load("config.yaml"), "scene_defaults/cannon/cannon/feed_lenght", 0.45)
    cfg = _set(cfg, "samples/cannon/trimm", 0.01)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("--configfile", str(f), "--config", f"results={tmp_path / 'results'}")
    assert rc != 0
    assert "2 problems, nothing was run" in out
    assert "feed_lenght = 0.45: unknown key (did you mean feed_length?)" in out
    assert "samples.cannon.trimm = 0.01: unknown key (did you mean trim?)" in out


def test_a_bad_atlas_config_stops_the_dry_run(tmp_path):
    cfg = _set(_load("atlas.yaml"), "scene_defaults/slow_drag/drag/end_gapp", 0.09)
    f = tmp_path / "atlas.yaml"
    f.write_text(yaml.safe_dump(cfg))
    results = tmp_path / "results"
    rc, out = snakemake_dry("atlas", "--config", f"atlas_config={f}", f"results={results}")
    assert rc != 0
    assert "scene_defaults.slow_drag.drag.end_gapp = 0.09: unknown key (did you mean end_gap?)" in out
    _refused(out, results)


# ------------------------------------------------------ the validation config

BAD_VALIDATION = {
    "top level": ("cpu_lok", "/tmp/x", 'cpu_lok = "/tmp/x": unknown key (did you mean cpu_lock?)'),
    "section": ("stability/limits/max_overlap", 0.5,
                "stability.limits.max_overlap = 0.5: unknown key (did you mean max_overlap_over_R"),
    "scene key": ("full_flume/reduced/reservoir/lenght", 0.3,
                  "full_flume.reduced.reservoir.lenght = 0.3: unknown key (did you mean length?)"),
    "case overrides": ("stability/cases/alpha1/overrides/materials/pairs/grain-grain/alpha", 1.0,
                       "stability.cases.alpha1.overrides.materials.pairs.grain-grain.alpha = 1.0: unknown key"),
    "knob key": ("speed_vs_error/knobs/width/key", "flume.widht",
                 "speed_vs_error.knobs.width.key = \"flume.widht\": 'widht' is not a key"),
    "type": ("ranks", "two", "'two' is not of type 'integer'"),
}


@pytest.mark.parametrize("path,value,message", BAD_VALIDATION.values(), ids=list(BAD_VALIDATION))
def test_a_bad_validation_config_stops_the_dry_run(tmp_path, path, value, message):
    vc = _set(_load("validation.yaml"), path, value)
    f = tmp_path / "validation.yaml"
    f.write_text(yaml.safe_dump(vc))
    results = tmp_path / "results"
    rc, out = snakemake_dry("validation", "--config", f"validation_config={f}", f"results={results}")
    assert rc != 0
    assert message in out, out[-3000:]
    _refused(out, results)


# ---------------------------------------------------------- the good configs

@pytest.mark.parametrize("args", [
    (),
    ("--configfile", "config/tiny.yaml"),
    ("--configfile", "config/full.yaml"),
    ("atlas",),
    ("validation", "speed_vs_error", "stability", "full_flume_validation", "flume_scatter"),
], ids=["config", "tiny", "full", "atlas", "validation"])
def test_the_project_configs_pass_with_no_schema_note(tmp_path, args):
    rc, out = snakemake_dry(*args, "--config", f"results={tmp_path / 'results'}")
    assert rc == 0, out[-3000:]
    # a DAG was built: jobs to run, or (the atlas, its runs all recorded) none
    assert "Job stats" in out or "Nothing to be done" in out
    assert SCHEMA_NOTE not in out and "No validator found" not in out


def _merged(name):
    cfg = _load("config.yaml")
    if name == "atlas.yaml":
        return _load(name)
    if name != "config.yaml":
        update_config(cfg, _load(name))
    return cfg


@pytest.mark.parametrize("name", ["config.yaml", "tiny.yaml", "full.yaml", "atlas.yaml"])
def test_the_filled_in_defaults_change_no_run(name):
    """Snakemake fills the schema's defaults into the config: the samples, runs,
    reduction options (and the atlas' record keys) must stay those of the raw config."""
    raw = _merged(name)
    filled = copy.deepcopy(raw)
    validate(filled, str(SCHEMAS / "config.schema.yaml"))
    assert filled != raw                       # some defaults were filled in

    def derived(cfg):
        samples, runs = sweep.expand(cfg)
        red = cfg.get("reduction", {}).get("postproc", {})
        keys = {r: atlas_runs.record_key(run, samples[run["sample"]], red) for r, run in runs.items()}
        return json.dumps([samples, runs, red, keys], sort_keys=True)
    assert derived(filled) == derived(raw)
    if "Fr" not in raw["sweep"]:               # Fr_by_method: no Fr filled in
        assert "Fr" not in filled["sweep"]
    param_check.check_config(filled)
    param_check.check_sweep(filled, *sweep.expand(filled))


def test_the_validation_defaults_change_no_run():
    raw = _load("validation.yaml")
    filled = copy.deepcopy(raw)
    validate(filled, str(SCHEMAS / "validation.schema.yaml"))
    assert json.dumps(specs.expand(filled), sort_keys=True, default=str) == \
        json.dumps(specs.expand(raw), sort_keys=True, default=str)
    param_check.check_validation(filled)


def _properties(schema, path=""):
    """(dotted path, subschema) of every named property of a schema."""
    for k, sub in (schema.get("properties") or {}).items():
        yield f"{path}{k}", sub
        yield from _properties(sub, f"{path}{k}.")
        if isinstance(sub.get("items"), dict):
            yield from _properties(sub["items"], f"{path}{k}[].")
        if isinstance(sub.get("additionalProperties"), dict):
            yield from _properties(sub["additionalProperties"], f"{path}{k}.*.")
    for k, sub in (schema.get("$defs") or {}).items():
        yield from _properties(sub, f"$defs.{k}.")


@pytest.mark.parametrize("name", ["config.schema.yaml", "validation.schema.yaml"])
def test_every_key_has_a_description_and_a_default(name):
    """A description each, and a default, or a description that says why none
    (required, or what its absence means)."""
    schema = yaml.safe_load((SCHEMAS / name).read_text())
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    seen = 0
    for path, sub in _properties(schema):
        seen += 1
        assert sub.get("description"), f"{name}: {path} has no description"
        if "default" not in sub:
            assert any(w in sub["description"] for w in ("default", "required", "absent")), \
                f"{name}: {path} has no default and says nothing of its absence"
    assert seen > 40


# ------------------------------------------------------------- the functions

def test_unknown_keys_names_the_path_the_value_and_the_nearest_keys():
    known = param_check.known_params("cannon")
    assert param_check.unknown_keys({"cannon": {"feed_lenght": 0.45}}, known, "scene_defaults.cannon.") == [
        "scene_defaults.cannon.cannon.feed_lenght = 0.45: unknown key (did you mean feed_length?)"]
    # derived keys (null defaults) are keys; the three pairs take alpha_c each
    assert param_check.unknown_keys({"cannon": {"duration": 0.5}, "obstacle": {"z_centre": None},
                                     "materials": {"pairs": {"grain-wall": {"alpha_c": 0.0}}}}, known) == []
    msg, = param_check.unknown_keys({"materials": {"pairs": {"wall-wall": {"e_n": 0.5}}}}, known)
    assert msg.startswith("materials.pairs.wall-wall = ") and "unknown key" in msg
    msg, = param_check.unknown_keys({"zzz": 1}, param_check.known_params("deposit"))
    assert "zzz = 1: unknown key (known: " in msg and "sample" in msg


def test_check_sweep_passes_the_scenes_checks_of_a_good_sweep_and_refuses_a_bad_one():
    cfg = _merged("config.yaml")
    validate(cfg, str(SCHEMAS / "config.schema.yaml"))
    samples, runs = sweep.expand(cfg)
    param_check.check_sweep(cfg, samples, runs)
    bad = _set(cfg, "scene_defaults/cannon/cannon/D_tir", -0.1)
    with pytest.raises(param_check.ConfigError, match=r"scene_defaults\.cannon\.cannon\.D_tir = -0\.1, allowed > 0"):
        param_check.check_sweep(bad, *sweep.expand(bad))


@pytest.mark.parametrize("old, new, value", [("cohesive_parameters", "cohesive_stiffness", True),
                                             ("cohesive_E_divisor", "cohesive_stiffness_divisor", 3.0)])
def test_a_renamed_key_is_refused_pointing_to_its_new_name(old, new, value):
    from pipeline.config_errors import ConfigError
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    cfg["sweep"].pop(new, None)
    cfg["sweep"][old] = value
    with pytest.raises(ConfigError, match=rf"sweep.{old} = .*: renamed, give it as sweep.{new}"):
        param_check.check_keys(cfg, SCHEMAS / "config.schema.yaml", "atlas.yaml")


def test_a_cohesive_choice_with_a_renamed_sweep_key_is_refused(tmp_path):
    cc = yaml.safe_load((ROOT / "config" / "cohesive_choices.yaml").read_text())
    c = next(c for c in cc["choices"] if (c.get("sweep") or {}).get("cohesive_stiffness_divisor"))
    c["sweep"] = {"cohesive_E_divisor": c["sweep"]["cohesive_stiffness_divisor"]}
    cc["publish"] = str(tmp_path / "pub")
    path = tmp_path / "cc.yaml"
    path.write_text(yaml.safe_dump(cc))
    rc, out = snakemake_dry("cohesive_choices", "--config", f"cohesive_choices_config={path}",
                            f"results={tmp_path / 'res'}")
    assert rc != 0 and f"choices[{c['name']}]" in out
    assert "sweep.cohesive_E_divisor = " in out and "renamed, give it as sweep.cohesive_stiffness_divisor" in out
