"""Templated LIGGGHTS input decks of the study's scenes, and how to run them.

- :mod:`decks.materials`  contact parameters -> ``fix property/global`` lines
- :mod:`decks.timestep`   critical time step of the walton law (SI units)
- :mod:`decks.render`     Jinja2 templates in ``decks/templates`` -> deck text
- :mod:`decks.run`        run a deck with ``bin/liggghts`` (optionally mpirun)
"""
from .materials import Materials, material_lines
from .timestep import critical_time_step
from .render import render_deck, TEMPLATE_DIR
from .run import run_deck, liggghts_version, LiggghtsError, PROJECT_ROOT

__all__ = [
    "Materials", "material_lines", "critical_time_step", "render_deck",
    "TEMPLATE_DIR", "run_deck", "liggghts_version", "LiggghtsError", "PROJECT_ROOT",
]
