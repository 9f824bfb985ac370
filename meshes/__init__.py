"""Triangle meshes (STL) of the obstacles and walls, generated from the scene
parameters with numpy-stl.  Lengths in m."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from stl import mesh as stl_mesh


def write_stl(path: str | Path, triangles: np.ndarray) -> Path:
    """Write ``triangles`` (n, 3, 3) in m as an ASCII STL file (LIGGGHTS reads ASCII)."""
    triangles = np.asarray(triangles, dtype=float)
    m = stl_mesh.Mesh(np.zeros(len(triangles), dtype=stl_mesh.Mesh.dtype))
    m.vectors[:] = triangles
    m.update_normals()
    path = Path(path)
    m.save(str(path), mode=stl_mesh.stl.Mode.ASCII)
    return path


def rectangle(origin, edge_u, edge_v) -> np.ndarray:
    """Two triangles spanning the parallelogram origin + s u + t v, s, t in [0, 1]."""
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, edge_u, edge_v))
    return np.array([[o, o + u, o + u + v], [o, o + u + v, o + v]])
