"""How a config's problems are told: :class:`ConfigError`, a value as the config
shows it, and the nearest known keys of a misspelt one.

Shared by the schema-key check (:mod:`pipeline.schema_keys`) and the scene-key and
value checks (:mod:`pipeline.param_check`), so that both name a problem alike.
"""
from __future__ import annotations

import difflib
import json

__all__ = ["ConfigError"]


class ConfigError(ValueError):
    """A config refused before any job starts; the message lists every problem."""

    def __init__(self, where: str, problems: list[str]):
        self.problems = list(problems)
        n = len(self.problems)
        head = f"{where}: {n} problem{'s' if n != 1 else ''}, nothing was run"
        super().__init__(head + "".join(f"\n  {p}" for p in self.problems))


def _raise(where: str, problems: list[str]) -> None:
    if problems:
        raise ConfigError(where, _unique(problems))


def _unique(items) -> list:
    return list(dict.fromkeys(items))


def _short(v, limit: int = 60) -> str:
    """A value as the config would show it (JSON), shortened."""
    try:
        text = json.dumps(v, default=str)
    except (TypeError, ValueError):
        text = repr(v)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _hint(key, known) -> str:
    """`` (did you mean x?)``, or the known keys when none is near."""
    known = [str(k) for k in known]
    low = {k.lower(): k for k in known}
    near = difflib.get_close_matches(str(key).lower(), list(low), n=3, cutoff=0.6)
    if near:
        return f" (did you mean {' or '.join(low[k] for k in near)}?)"
    return f" (known: {', '.join(sorted(known))})" if known else " (this section takes no key)"
