"""How one parameter set differs from another: nested parameters by dotted key,
and the keys a variant changes (the validation's sensitivity variants and
tables name a variant by what it changes; :mod:`pipeline.validation.specs`
decides from it which variants deposit their own fill)."""
from __future__ import annotations

__all__ = ["FILL_KEYS", "flat_keys", "changed_keys", "changes_the_fill"]


#: the full flume's parameters read before the gate opens: a variant changing one
#: deposits its own fill.  The lid and the cut are applied to any fill (a fill read
#: back is cut again), the materials are the flow's (the base's fill is reused:
#: its contact history restarts at the opening anyway).
FILL_KEYS = ("fill.", "rest.", "reservoir.length", "reservoir.height_upper",
             "reservoir.height_at_gate", "flume.")


def flat_keys(d: dict, prefix: str = "") -> dict:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``: a nested parameter set by dotted keys."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_keys(v, key + "."))
        else:
            out[key] = v
    return out


def changed_keys(overrides: dict, base_overrides: dict) -> dict:
    """The dotted keys that ``overrides`` sets to another value than
    ``base_overrides`` does (absent there counts as another), with their values;
    ``fill.from_data`` left out (the rule sets it: where a fill is read, not what)."""
    base = flat_keys(base_overrides)
    return {k: v for k, v in flat_keys(overrides).items()
            if k != "fill.from_data" and base.get(k, "(absent)") != v}


def changes_the_fill(overrides: dict, base_overrides: dict) -> bool:
    """Whether ``overrides`` sets a :data:`FILL_KEYS` parameter to another
    value than ``base_overrides`` (``fill.from_data`` excepted)."""
    return any(k.startswith(FILL_KEYS) for k in changed_keys(overrides, base_overrides))
