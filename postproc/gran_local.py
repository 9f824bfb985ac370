"""Column names of LIGGGHTS' ``compute pair/gran/local`` and ``wall/gran/local`` arrays.

A ``dump local`` of such a compute names its columns ``c_ID[1]``, ``c_ID[2]``...
in the order of the compute's keywords; this maps them to names that say what
they hold (``x1``, ``id2``, ``fx``, ...), to be applied with
:func:`postproc.dumpio.rename_columns`. No file is read here.
"""

from __future__ import annotations

from typing import Sequence

__all__ = ["gran_local_column_names"]

_GRAN_LOCAL_WIDTHS = {
    "pos": ("x1", "y1", "z1", "x2", "y2", "z2"),
    "vel": ("vx1", "vy1", "vz1", "vx2", "vy2", "vz2"),
    "id": ("id1", "id2", "periodic"),
    "force": ("fx", "fy", "fz"),
    "force_normal": ("fnx", "fny", "fnz"),
    "force_tangential": ("ftx", "fty", "ftz"),
    "torque": ("tqx", "tqy", "tqz"),
    "contactArea": ("contact_area",),
    "contactPoint": ("cpx", "cpy", "cpz"),
    "delta": ("delta",),
    "heatFlux": ("heat_flux",),
}


def gran_local_column_names(compute_id: str, keywords: Sequence[str] = ("pos", "id", "force"),
                            n_history: int = 0, wall: bool = False) -> dict:
    """Map ``c_ID[k]`` dump-local column names to meaningful names.

    LIGGGHTS ``compute ID all pair/gran/local kw1 kw2 ...`` produces one local
    array whose columns follow the keyword order given (widths from the
    LIGGGHTS documentation: pos 6, vel 6, id 3, force 3, force_normal 3,
    force_tangential 3, torque 3, history ``n_history``, contactArea 1,
    contactPoint 3, delta 1, heatFlux 1). With ``wall=True`` (``compute
    wall/gran/local``) the ``id`` triple is (mesh id, triangle id, particle id),
    named ``mesh_id``, ``tri_id``, ``id1``.

    Returns
    -------
    dict
        ``{"c_ID[1]": "x1", ...}``, usable to rename a snapshot's columns.

    The history entries are named ``hist1``..``histN``; the contact models of
    this project store the Walton normal state in one of them (the lead maps
    it to ``state`` when calling :func:`postproc.contacts.count_by_state`).
    """
    names = []
    for kw in keywords:
        if kw == "history":
            names.extend(f"hist{i + 1}" for i in range(n_history))
        elif kw == "id" and wall:
            names.extend(("mesh_id", "tri_id", "id1"))
        elif kw in _GRAN_LOCAL_WIDTHS:
            names.extend(_GRAN_LOCAL_WIDTHS[kw])
        else:
            raise ValueError(f"unknown pair/gran/local keyword {kw!r}")
    return {f"c_{compute_id}[{i + 1}]": nm for i, nm in enumerate(names)}
