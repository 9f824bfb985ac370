"""Config files read strictly: a YAML mistake is refused with its file and line.

PyYAML (which Snakemake uses for ``--configfile``) keeps the last of a key given
twice without a word, reads the YAML 1.1 words ``yes``/``no``/``on``/``off``/``y``/``n``
as booleans (an obstacle named ``off`` becomes ``False``) and ``1e-3`` (no dot) as
text, and a syntax error reaches the user as "not valid JSON or YAML" with no
file or line. :func:`load` reads a config with PyYAML's safe loader and refuses
each of these, naming file, line and what to write instead; :func:`check_files`
lists every problem of several files in one :class:`~pipeline.config_errors.ConfigError`.
"""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from pipeline.config_errors import ConfigError

__all__ = ["load", "check_files", "problems_of"]

# YAML 1.1 booleans that are not the words true/false: what a user rarely means
_SURPRISE_BOOL = re.compile(r"^(y|Y|yes|Yes|YES|n|N|no|No|NO|on|On|ON|off|Off|OFF)$")
# a number in exponent form that YAML 1.1 reads as text (it wants a dot and a signed exponent)
_TEXT_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


class _StrictLoader(yaml.SafeLoader):
    """The safe loader, recording what a user would not mean (see the module doc)."""

    def __init__(self, stream, source: str):
        super().__init__(stream)
        self.source = source
        self.problems: list[str] = []

    def _where(self, node) -> str:
        return f"{self.source}:{node.start_mark.line + 1}"

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = key_node.value
                if key in seen:
                    self.problems.append(f"{self._where(key_node)}: key {key!r} given twice (also line "
                                         f"{seen[key]}); YAML keeps only the last: give it once")
                else:
                    seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_bool(self, node):
        value = super().construct_yaml_bool(node)
        if node.style is None and _SURPRISE_BOOL.match(node.value):
            self.problems.append(f"{self._where(node)}: {node.value!r} is read as the boolean {value} "
                                 f"(YAML 1.1); write {str(value).lower()} for a switch, or quote it "
                                 f"('{node.value}') for a name")
        return value

    def construct_yaml_str(self, node):
        value = super().construct_yaml_str(node)
        if node.style is None and _TEXT_NUMBER.match(node.value):
            m = float(node.value)
            self.problems.append(f"{self._where(node)}: {node.value!r} is read as text, not a number "
                                 f"(YAML 1.1 wants a dot: write {m!r}), or quote it for a name")
        return value


_StrictLoader.add_constructor("tag:yaml.org,2002:bool", _StrictLoader.construct_yaml_bool)
_StrictLoader.add_constructor("tag:yaml.org,2002:str", _StrictLoader.construct_yaml_str)


def problems_of(path: str | Path, what: str = "config") -> tuple[object, list[str]]:
    """(the document, its problems) of a YAML file: a syntax error, duplicate
    keys, YAML 1.1 booleans and exponent numbers read as text, each with
    ``file:line``, and a document that is not a mapping (a ``what``). The
    document is None when it could not be read."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        return None, [f"{source}: no such file"]
    except (OSError, UnicodeDecodeError) as e:
        return None, [f"{source}: cannot be read as UTF-8 text ({e})"]
    loader = _StrictLoader(text, source)
    try:
        doc = loader.get_single_data()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = " ".join(x for x in (e.context, e.problem) if x)
        return None, [f"{where}: not valid YAML: {problem}"]
    except yaml.YAMLError as e:
        return None, [f"{source}: not valid YAML: {e}"]
    finally:
        loader.dispose()
    if doc is not None and not isinstance(doc, dict) and not loader.problems:
        return doc, [f"{source}: a {what} is a mapping of keys (key: value), not a {type(doc).__name__}"]
    return doc, loader.problems


def load(path: str | Path, what: str = "config") -> dict:
    """The mapping in a YAML config file, or a :class:`ConfigError` naming file and line."""
    doc, problems = problems_of(path, what)
    if problems:
        raise ConfigError(str(path), problems)
    return doc or {}


def check_files(paths, where: str = "config") -> None:
    """Every problem of the config files ``paths`` (:func:`problems_of`), as one
    :class:`ConfigError`; nothing when all read as meant."""
    out: list[str] = []
    for p in paths:
        out += problems_of(p)[1]
    if out:
        raise ConfigError(where, out)
