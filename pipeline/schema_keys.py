"""A config's keys against its JSON schema (workflow/schemas/), each unknown one
with the nearest known ones.

Called by the Snakefile before Snakemake's own schema validation, whose message
names no near key (``additionalProperties: false`` only says that one is not
allowed). ``$ref`` to the same file or to a file beside it is followed.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import yaml

from pipeline.config_errors import _hint, _raise, _short

__all__ = ["check_keys", "RENAMED_KEYS"]

#: config keys renamed (one name per concept): (parent key, old name) -> new name;
#: the old name is refused with a message pointing to the new one, never read
RENAMED_KEYS = {
    ("sweep", "cohesive_parameters"): "cohesive_stiffness",
    ("sweep", "cohesive_E_divisor"): "cohesive_stiffness_divisor",
}


@lru_cache(maxsize=None)
def _load_schema(path: str) -> dict:
    return yaml.safe_load(Path(path).read_text())


def _deref(schema: dict, base: Path):
    """Follow ``$ref`` (``#/...`` in the same file, or a file next to it)."""
    seen = 0
    while isinstance(schema, dict) and "$ref" in schema and seen < 20:
        ref = schema["$ref"]
        file, _, pointer = ref.partition("#")
        if file:
            base = (base.parent / file) if base.suffix else (base / file)
        root = _load_schema(str(base))
        node = root
        for part in [p for p in pointer.split("/") if p]:
            node = node[part]
        schema, seen = node, seen + 1
    return schema, base


def _schema_keys(data, schema: dict, base: Path, prefix: str, out: list) -> None:
    schema, base = _deref(schema, base)
    if not isinstance(schema, dict):
        return
    if isinstance(data, dict):
        props = schema.get("properties") or {}
        extra = schema.get("additionalProperties", True)
        parent = prefix.rstrip(".").rsplit(".", 1)[-1].split("[", 1)[0]
        for k, v in data.items():
            path = f"{prefix}{k}"
            new = RENAMED_KEYS.get((parent, k))
            if new is not None and k not in props:
                out.append(f"{path} = {_short(v)}: renamed, give it as {prefix}{new}")
            elif k in props:
                _schema_keys(v, props[k], base, path + ".", out)
            elif extra is False:
                out.append(f"{path} = {_short(v)}: unknown key{_hint(k, props)}")
            elif isinstance(extra, dict):
                _schema_keys(v, extra, base, path + ".", out)
    elif isinstance(data, list) and isinstance(schema.get("items"), dict):
        for i, v in enumerate(data):
            _schema_keys(v, schema["items"], base, f"{prefix.rstrip('.')}[{i}].", out)


def check_keys(config: dict, schema_file, where: str = "config") -> None:
    """Refuse the keys of ``config`` that its JSON schema does not know (where
    it has ``additionalProperties: false``), each with the nearest known ones;
    called before Snakemake's own validation, whose message names no near key."""
    out: list[str] = []
    path = Path(schema_file)
    _schema_keys(config, _load_schema(str(path)), path, "", out)
    _raise(where, out)
