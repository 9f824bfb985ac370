"""Templated LIGGGHTS input decks of the study's scenes, and how to run them.

- :mod:`decks.scenes`     the scenes (one module each, a registry), rendered and run
- :mod:`decks.params`     parameter sets: defaults, merging, checked reads, ParameterError
- :mod:`decks.materials`  contact parameters -> ``fix property/global`` lines
- :mod:`decks.timestep`   critical time step of the walton law, a scene's step (SI units)
- :mod:`decks.datafile`   LAMMPS data files (samples, lattices, beds)
- :mod:`decks.samples`    deposit samples: location, description, overlap removal, lattices
- :mod:`decks.obstacles`  obstacles: screens, placement, meshes and force variables
- :mod:`decks.render`     Jinja2 templates in ``decks/templates`` -> deck text
- :mod:`decks.run`        run a deck with ``bin/liggghts`` (optionally mpirun)
- :mod:`decks.procs`      a run's process tree, and killing all of it
- :mod:`decks.run_size`   a run's size (grains x steps) and what it writes, from its parameters
- :mod:`decks.material_parameters` the material parameters a study can vary, and their ranges
- :mod:`decks.verification` the contact laws' verification decks

The DEM layer knows nothing of sweeps, configs or records (those are
:mod:`pipeline`'s) and imports neither :mod:`postproc` nor :mod:`pipeline`.
"""
from .materials import Materials, material_lines
from .timestep import critical_time_step
from .render import render_deck, TEMPLATE_DIR
from .run import run_deck, liggghts_version, LiggghtsError, PROJECT_ROOT

__all__ = [
    "Materials", "material_lines", "critical_time_step", "render_deck",
    "TEMPLATE_DIR", "run_deck", "liggghts_version", "LiggghtsError", "PROJECT_ROOT",
]
