"""Render the deck templates of ``decks/templates`` (Jinja2).

Templates use ``StrictUndefined``: a parameter the template needs and the
parameter set lacks is an error naming it, not an empty string in the deck.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import jinja2

TEMPLATE_DIR = Path(__file__).resolve().parent / "templates"

_env = jinja2.Environment(
    loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
    undefined=jinja2.StrictUndefined,
    keep_trailing_newline=True,
    trim_blocks=True,
    lstrip_blocks=True,
)
_env.filters["g"] = lambda v, digits=10: f"{float(v):.{digits}g}"


def render_deck(template: str, params: dict) -> str:
    """Deck text of ``template`` (a file name in decks/templates) for ``params``."""
    try:
        return _env.get_template(template).render(**params)
    except jinja2.UndefinedError as exc:
        raise KeyError(f"deck template {template}: missing parameter ({exc.message})") from None


def deck_hash(text: str) -> str:
    """sha256 of a rendered deck (provenance of results)."""
    return hashlib.sha256(text.encode()).hexdigest()
