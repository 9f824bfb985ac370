"""A target's own config (config/atlas.yaml, parametric.yaml, materials.yaml):
read strictly and checked as any sweep config, then its section against its
own schema, before anything is expanded."""
from __future__ import annotations

import os

from pipeline import config_paths, config_yaml, param_check

__all__ = ["load_target_config"]


def load_target_config(config_file: str, schema_dir: str, section: str) -> dict:
    """The config of ``config_file``: its keys against the sweep's schema (the
    nearest known key named), Snakemake's validation (which fills in the
    defaults the rules read) of the whole and of ``section`` against
    ``<section>.schema.yaml``, the reduction's options, the scenes' own checks
    of its keys and values, and ``<section>.publish`` a folder name it may hold
    (written only by its target)."""
    from snakemake.utils import validate
    from postproc.options import check_postproc
    conf = config_yaml.load(config_file, "target config")     # strict: file and line of a YAML mistake
    param_check.check_keys(conf, os.path.join(schema_dir, "config.schema.yaml"), config_file)
    validate(conf, os.path.join(schema_dir, "config.schema.yaml"))
    validate(conf[section], os.path.join(schema_dir, f"{section}.schema.yaml"))
    check_postproc(conf.get("reduction", {}).get("postproc", {}))
    config_paths.check_output_dirs({f"{section}.publish": conf[section]["publish"]}, config_file, writable=False)
    return conf
