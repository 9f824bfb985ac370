"""Grain-state reductions in measurement volumes (scenes.md section 6).

Frame: X along the flume (the flow goes toward the obstacle), Y normal to the
base (altitude; the base plane is ``y = base_y``, 0 by default), Z across
(side walls at z = 0 and z = W = 0.20 m). Units: m, m/s, m^3 unless said.

Upstream distance: D_o >= 0 is measured from the obstacle face ``x_face``
against the flow, so a volume at D_o is centred on
``x = x_face - direction * D_o`` with ``direction = +1`` when the flow goes
toward +X (full flume) and ``-1`` when it goes toward -X (the cannon writes
"along -X, the sign depends on the frame").

Per-snapshot functions are pure; the ``*Accumulator`` classes add snapshots
up for steady-phase means with memory independent of the number of
snapshots (fixed-size bins).

The basal velocity against D_o and the influence length D_c are in
:mod:`postproc.influence` (importable from here too).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from scipy.spatial import cKDTree

# the basal velocity and D_c are their own concern; importable from here as before
from .influence import (D_C_RULES, basal_velocity_vs_distance, check_influence_rule,
                        influence_length, parabola_vertex, transit_lag_s)

__all__ = [
    "Volume",
    "upstream_x",
    "centre_volume",
    "wall_volume",
    "basal_volume",
    "flow_thickness",
    "touching_mask",
    "velocity_profile",
    "SliceAccumulator",
    "depth_average",
    "solid_fraction_profile",
    "PhiAccumulator",
    "mean_over_depth",
    "coordination_number",
    "dead_zone_shape",
    "coordination_from_counts",
    "basal_velocity_vs_distance",
    "transit_lag_s",
    "influence_length",
    "check_influence_rule",
    "D_C_RULES",
    "parabola_vertex",
    "dead_zone_volume",
    "dead_zone_length",
    "pick_instants",
]


# --------------------------------------------------------------------------- #
# measurement volumes
# --------------------------------------------------------------------------- #

@dataclass(frozen=True)
class Volume:
    """Rectangular measurement volume: centre (x_c, y_c, z_c), size (dx, dy, dz), m.

    A grain belongs to it when its centre is inside (half-open ``[lo, hi)``),
    except for the solid fraction, which uses the x-z footprint only (see
    :func:`solid_fraction_profile`).
    """

    x_c: float
    y_c: float
    z_c: float
    dx: float
    dy: float
    dz: float

    @property
    def lo(self) -> np.ndarray:
        return np.array([self.x_c - self.dx / 2, self.y_c - self.dy / 2, self.z_c - self.dz / 2])

    @property
    def hi(self) -> np.ndarray:
        return np.array([self.x_c + self.dx / 2, self.y_c + self.dy / 2, self.z_c + self.dz / 2])

    def contains(self, pos: np.ndarray) -> np.ndarray:
        """Boolean mask of the rows of ``pos`` (n, 3; m) whose point is inside."""
        lo, hi = self.lo, self.hi
        return np.all((pos >= lo) & (pos < hi), axis=1)

    def contains_xz(self, pos: np.ndarray) -> np.ndarray:
        """Mask of the points inside the x-z footprint (any y)."""
        lo, hi = self.lo, self.hi
        return ((pos[:, 0] >= lo[0]) & (pos[:, 0] < hi[0])
                & (pos[:, 2] >= lo[2]) & (pos[:, 2] < hi[2]))

    def as_dict(self) -> dict:
        return {"x_c_m": self.x_c, "y_c_m": self.y_c, "z_c_m": self.z_c,
                "dx_m": self.dx, "dy_m": self.dy, "dz_m": self.dz}


def upstream_x(x_face: float, D_o: float, direction: int = 1) -> float:
    """X (m) of the point at distance D_o (m) upstream of the obstacle face."""
    if direction not in (1, -1):
        raise ValueError("direction must be +1 or -1")
    return x_face - direction * D_o


def centre_volume(x_face: float, D_o: float, z_centre: float = 0.10, dx: float = 0.04,
                  dz: float = 0.04, height: float = 0.15, base_y: float = 0.0,
                  direction: int = 1) -> Volume:
    """Full-depth volume at mid-width (thickness, centre profiles): dx = dz = 4 cm.

    It spans ``base_y .. base_y + height`` (m) in Y (height: the wall height,
    15 cm, by default).
    """
    return Volume(upstream_x(x_face, D_o, direction), base_y + height / 2, z_centre,
                  dx, height, dz)


def wall_volume(x_face: float, D_o: float, dz: float = 0.004, dx: float = 0.04,
                z_wall: float = 0.0, height: float = 0.15, base_y: float = 0.0,
                direction: int = 1, side: str = "low") -> Volume:
    """Volume against a side wall for the wall velocity profile: dz = 0.4 cm, dx = 4 cm.

    ``side="low"``: the wall at ``z_wall`` (0) bounds the volume from below,
    centre ``z = z_wall + dz/2`` (scenes.md: "z = dz/2"); ``side="high"``: the
    wall at ``z_wall`` (e.g. W = 0.20 m) bounds it from above.
    """
    if side not in ("low", "high"):
        raise ValueError("side must be 'low' or 'high'")
    zc = z_wall + dz / 2 if side == "low" else z_wall - dz / 2
    return Volume(upstream_x(x_face, D_o, direction), base_y + height / 2, zc, dx, height, dz)


def basal_volume(x_face: float, D_o: float, z_centre: float = 0.10, dx: float = 0.04,
                 dz: float = 0.04, dy: float = 0.01, base_y: float = 0.0,
                 direction: int = 1) -> Volume:
    """Basal volume at mid-width: dy = 1 cm against the base, dx = dz = 4 cm."""
    return Volume(upstream_x(x_face, D_o, direction), base_y + dy / 2, z_centre, dx, dy, dz)


# --------------------------------------------------------------------------- #
# thickness
# --------------------------------------------------------------------------- #

def touching_mask(pos: np.ndarray, radius: np.ndarray, candidates: np.ndarray,
                  rel_tol: float = 1e-6) -> np.ndarray:
    """Which ``candidates`` (bool mask) touch at least one other grain.

    Two grains touch when ``|x_i - x_j| <= (r_i + r_j) * (1 + rel_tol)``
    (overlap >= 0 up to round-off; ``rel_tol`` lets exactly tangent spheres of
    a test lattice count). Neighbours are searched among all grains given, not
    only the candidates, so a grain at the edge of a volume touching one
    outside it counts. Returns a bool mask over all grains (False off candidates).
    """
    out = np.zeros(pos.shape[0], dtype=bool)
    if not candidates.any():
        return out
    rmax = float(np.max(radius))
    # Neighbours of candidates lie within 2 rmax of the candidates' bounding box.
    cpos = pos[candidates]
    lo = cpos.min(axis=0) - 2.0 * rmax * (1 + rel_tol)
    hi = cpos.max(axis=0) + 2.0 * rmax * (1 + rel_tol)
    near = np.all((pos >= lo) & (pos <= hi), axis=1)
    idx = np.flatnonzero(near)
    tree = cKDTree(pos[idx])
    pairs = tree.query_pairs(2.0 * rmax * (1 + rel_tol), output_type="ndarray")
    if pairs.size == 0:
        return out
    i, j = idx[pairs[:, 0]], idx[pairs[:, 1]]
    d = np.linalg.norm(pos[i] - pos[j], axis=1)
    touch = d <= (radius[i] + radius[j]) * (1 + rel_tol)
    out[i[touch]] = True
    out[j[touch]] = True
    return out & candidates


def flow_thickness(pos: np.ndarray, radius: np.ndarray, volume: Volume,
                   base_y: float = 0.0, in_contact: Optional[np.ndarray] = None,
                   surface: str = "centre", rel_tol: float = 1e-6) -> float:
    """Flow thickness h (m) in ``volume``: Y of the highest grain touching another.

    scenes.md: "the Y of the highest grain that touches at least one other
    grain (saltating grains above the flow are ignored)". The grain's Y is its
    **centre** (``surface="centre"``, the literal reading, default), measured
    from the base ``base_y``; ``surface="top"`` adds its radius (free surface
    at the top of that grain). Contact is geometric (:func:`touching_mask`),
    or given by ``in_contact`` (e.g. ``c_ncontact > 0`` from the dump).

    Returns NaN if no grain in the volume touches another.
    """
    inside = volume.contains(pos)
    if in_contact is None:
        touching = touching_mask(pos, radius, inside, rel_tol)
    else:
        touching = inside & np.asarray(in_contact, dtype=bool)
    if not touching.any():
        return float("nan")
    k = np.flatnonzero(touching)
    top = pos[k, 1] + (radius[k] if surface == "top" else 0.0)
    if surface not in ("centre", "top"):
        raise ValueError("surface must be 'centre' or 'top'")
    return float(np.max(top) - base_y)


# --------------------------------------------------------------------------- #
# velocity profiles
# --------------------------------------------------------------------------- #

def _slice_edges(y_lo: float, y_hi: float, dy: float) -> np.ndarray:
    n = int(np.ceil((y_hi - y_lo) / dy - 1e-9))
    return y_lo + dy * np.arange(n + 1)


def velocity_profile(pos: np.ndarray, vel: np.ndarray, volume: Volume, dy: float = 0.001):
    """Velocity profile in ``volume``, sliced in Y every ``dy`` (m; 0.1 cm default).

    Each slice value is the mean velocity (m/s, 3 components) of the grains
    whose centres are in the slice (scenes.md: wall profiles). Empty slices
    give NaN.

    Returns
    -------
    (y_mid, v_mean, count) : arrays of shape (n,), (n, 3), (n,)
        ``y_mid`` is the slice mid-height (absolute Y, m).
    """
    acc = SliceAccumulator(volume, dy)
    acc.add(pos, vel)
    return acc.result()


class SliceAccumulator:
    """Accumulates a Y-sliced velocity profile over snapshots.

    The steady-phase mean in a slice is pooled over grains and snapshots:
    sum of the velocities of all grains seen in the slice, divided by their
    number (a grain-weighted mean, the same as the mean of the per-snapshot
    profiles when the slice population is steady). Memory: O(slices).
    """

    def __init__(self, volume: Volume, dy: float = 0.001):
        self.volume = volume
        self.dy = float(dy)
        lo, hi = volume.lo, volume.hi
        self.edges = _slice_edges(lo[1], hi[1], self.dy)
        n = self.edges.size - 1
        self.count = np.zeros(n)
        self.vsum = np.zeros((n, 3))
        self.n_snapshots = 0

    def add(self, pos: np.ndarray, vel: np.ndarray) -> None:
        m = self.volume.contains(pos)
        k = np.floor((pos[m, 1] - self.edges[0]) / self.dy).astype(int)
        k = np.clip(k, 0, self.count.size - 1)
        self.count += np.bincount(k, minlength=self.count.size)
        for c in range(3):
            self.vsum[:, c] += np.bincount(k, weights=vel[m, c], minlength=self.count.size)
        self.n_snapshots += 1

    def result(self):
        y_mid = 0.5 * (self.edges[:-1] + self.edges[1:])
        with np.errstate(invalid="ignore", divide="ignore"):
            v = self.vsum / self.count[:, None]
        return y_mid, v, self.count.copy()


def depth_average(y_mid: np.ndarray, u: np.ndarray, h: float, base_y: float = 0.0) -> float:
    """Depth-averaged value of a sliced profile over the flow depth (unit of u).

    ``<u> = (1/h) * integral_0^h u dy``, approximated by the mean over the
    slices whose mid-height lies in ``[base_y, base_y + h]`` (equal slice
    widths; empty slices, NaN, are skipped). This is the <U_x> of Fr.
    """
    return layer_mean(y_mid, u, base_y, base_y + h)


def layer_mean(y_mid: np.ndarray, u: np.ndarray, y_lo: float, y_hi: float) -> float:
    """Mean of a sliced (or plane) profile over the slices whose mid-height
    lies in ``[y_lo, y_hi]`` (m; equal slice widths, NaN skipped); NaN if none."""
    tol = 1e-9  # m: round-off guard for a slice mid-height exactly at a bound
    y_mid, u = np.asarray(y_mid, dtype=float), np.asarray(u, dtype=float)
    m = (y_mid >= y_lo - tol) & (y_mid <= y_hi + tol) & np.isfinite(u)
    return float(np.mean(u[m])) if m.any() else float("nan")


def profile_layers(y_m, u_centre_m_s, u_wall_m_s, y_phi_m, phi, h_m: float, d_m: float) -> dict:
    """The layered structure of the flow at one station, from its profiles
    (heights above the base in m, velocities in m/s; NaN or None = empty).

    Layers one grain diameter ``d_m`` thick: basal ``[0, d]``, top
    ``[h - d, h]``, middle ``[d, h - d]``.  Returns the wall profile's basal
    and top-layer velocities and their difference, the centre's basal
    velocity and its excess over the wall's, and Phi in the basal and middle
    layers (the qualitative figures of numerical_results.yaml).
    """
    wall_base = layer_mean(y_m, u_wall_m_s, 0.0, d_m)
    wall_top = layer_mean(y_m, u_wall_m_s, h_m - d_m, h_m)
    centre_base = layer_mean(y_m, u_centre_m_s, 0.0, d_m)
    return {"u_wall_base_m_s": wall_base, "u_wall_top_m_s": wall_top,
            "u_wall_top_minus_base_m_s": wall_top - wall_base,
            "u_centre_base_m_s": centre_base, "u_centre_minus_wall_base_m_s": centre_base - wall_base,
            "phi_basal": layer_mean(y_phi_m, phi, 0.0, d_m),
            "phi_middle": layer_mean(y_phi_m, phi, d_m, h_m - d_m)}


# --------------------------------------------------------------------------- #
# solid fraction
# --------------------------------------------------------------------------- #

def solid_fraction_profile(pos: np.ndarray, radius: np.ndarray, volume: Volume,
                           dy_plane: float):
    """Solid fraction Phi(y) by sphere slicing (scenes.md section 6).

    The volume is cut by horizontal planes every ``dy_plane`` (m; the study
    uses R_m / 15) from its bottom to its top (inclusive). Phi at a plane is
    the total area of the sphere sections in that plane divided by dx * dz:
    whole grain volumes count, not centres. A grain contributes when its
    centre lies in the x-z footprint of the volume (whatever its Y); its
    section is not clipped at the footprint edges (documented choice: the
    parts of edge grains that stick out balance, on average, those of the
    grains outside that stick in, so the estimate is unbiased for a
    homogeneous medium; for a lattice aligned with the volume it is exact).

    Returns
    -------
    (y_planes, phi) : arrays, m and dimensionless
    """
    acc = PhiAccumulator(volume, dy_plane)
    acc.add(pos, radius)
    return acc.result()


class PhiAccumulator:
    """Accumulates the sphere-slicing Phi(y) over snapshots (mean over snapshots)."""

    def __init__(self, volume: Volume, dy_plane: float):
        if dy_plane <= 0:
            raise ValueError("dy_plane must be > 0")
        self.volume = volume
        self.dy = float(dy_plane)
        lo, hi = volume.lo, volume.hi
        n = int(np.floor((hi[1] - lo[1]) / self.dy + 1e-9)) + 1
        self.y = lo[1] + self.dy * np.arange(n)
        self.area_sum = np.zeros(n)
        self.footprint = volume.dx * volume.dz
        self.n_snapshots = 0

    def add(self, pos: np.ndarray, radius: np.ndarray) -> None:
        m = self.volume.contains_xz(pos)
        yc = pos[m, 1]
        r = radius[m]
        y0 = self.y[0]
        # planes k with |y_k - yc| < r
        k_lo = np.maximum(np.ceil((yc - r - y0) / self.dy - 1e-12).astype(np.int64), 0)
        k_hi = np.minimum(np.floor((yc + r - y0) / self.dy + 1e-12).astype(np.int64),
                          self.y.size - 1)
        cnt = np.maximum(k_hi - k_lo + 1, 0)
        if cnt.sum() > 0:
            g = np.repeat(np.arange(yc.size), cnt)
            start = np.repeat(k_lo - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
            k = start + np.arange(g.size)
            d = self.y[k] - yc[g]
            a = np.pi * np.clip(r[g] ** 2 - d * d, 0.0, None)
            self.area_sum += np.bincount(k, weights=a, minlength=self.y.size)
        self.n_snapshots += 1

    def result(self):
        if self.n_snapshots == 0:
            return self.y.copy(), np.full(self.y.size, np.nan)
        return self.y.copy(), self.area_sum / (self.footprint * self.n_snapshots)


def mean_over_depth(y: np.ndarray, phi: np.ndarray, h: float, base_y: float = 0.0) -> float:
    """Mean of a plane profile over ``[base_y, base_y + h]`` (the flow's mean Phi)."""
    return layer_mean(y, phi, base_y, base_y + h)


# --------------------------------------------------------------------------- #
# coordination
# --------------------------------------------------------------------------- #

def coordination_number(ids_in_volume: np.ndarray, pair_id1: np.ndarray,
                        pair_id2: np.ndarray, wall_ids: Optional[np.ndarray] = None) -> float:
    """Coordination number Z in a volume (dimensionless).

    scenes.md: (2 x grain-grain contacts + grain-wall contacts) / number of
    grains. Computed per grain: each grain of the volume counts its
    grain-grain contacts (with any grain) and its wall/obstacle contacts;
    Z is the sum over the volume's grains divided by their number. For
    contacts between grains both inside, that is exactly
    ``(2 N_gg + N_gw) / N``; a contact with a grain outside the volume counts
    once (half of a shared contact), the usual convention.

    ``pair_id1``/``pair_id2``: the two grain ids of each grain-grain contact;
    ``wall_ids``: the grain id of each grain-wall (or obstacle) contact.
    """
    ids = np.asarray(ids_in_volume).astype(np.int64)
    if ids.size == 0:
        return float("nan")
    ends = [np.asarray(pair_id1).astype(np.int64), np.asarray(pair_id2).astype(np.int64)]
    if wall_ids is not None:
        ends.append(np.asarray(wall_ids).astype(np.int64))
    allends = np.concatenate(ends)
    n_ends = int(np.isin(allends, ids).sum())
    return n_ends / ids.size


def coordination_from_counts(counts: np.ndarray) -> float:
    """Z from per-grain contact counts: the mean count. For the study's Z the
    counts must hold the wall contacts too: a ``c_ncontact`` dump column
    (grain-grain only) plus :func:`postproc.wall_contacts.wall_contact_counts`."""
    c = np.asarray(counts, dtype=float)
    return float(np.mean(c)) if c.size else float("nan")


# --------------------------------------------------------------------------- #
# dead zone
# --------------------------------------------------------------------------- #

def dead_zone_volume(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, x_face: float,
                     z_lo: float = 0.08, z_hi: float = 0.12, upstream_extent: float = 0.15,
                     v_max: float = 1.0, direction: int = 1) -> float:
    """Summed volume (m^3) of the dead-zone grains in one snapshot.

    scenes.md: grains directly upstream of the obstacle (``z_lo < z < z_hi``,
    8-12 cm for the 4 cm obstacle at mid-width) slower than ``v_max`` = 1 m/s.
    "Directly upstream" is taken as ``0 <= D < upstream_extent`` with D the
    upstream distance of the grain centre from the face (default 15 cm, the
    influence length; documented choice). Speed = norm of the velocity.
    Volume of a grain: (4/3) pi r^3.
    """
    D = direction * (x_face - pos[:, 0])
    speed = np.linalg.norm(vel, axis=1)
    m = ((pos[:, 2] > z_lo) & (pos[:, 2] < z_hi) & (D >= 0) & (D < upstream_extent)
         & (speed < v_max))
    return float(np.sum(4.0 / 3.0 * np.pi * radius[m] ** 3))


def dead_zone_shape(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, x_face: float,
                    z_lo: float, z_hi: float, upstream_extent: float = 0.15, v_max: float = 1.0,
                    direction: int = 1, base_y: float = 0.0, quantile: float = 0.95) -> tuple[float, float]:
    """(height, length) in m of the dead zone in one snapshot: the grains of
    :func:`dead_zone_volume`, their tops above the base (y - base_y + r) and
    their far ends upstream of the face (D + r), each at ``quantile`` (0.95:
    a stray slow grain does not set it). NaN without dead-zone grains."""
    D = direction * (x_face - pos[:, 0])
    speed = np.linalg.norm(vel, axis=1)
    m = ((pos[:, 2] > z_lo) & (pos[:, 2] < z_hi) & (D >= 0) & (D < upstream_extent)
         & (speed < v_max))
    if not m.any():
        return float("nan"), float("nan")
    return (float(np.quantile(pos[m, 1] - base_y + radius[m], quantile)),
            float(np.quantile(D[m] + radius[m], quantile)))


def dead_zone_length(V_zm_m3: float, phi_i: float, l_o: float, h_o: float) -> float:
    """Dead-zone length l_zm (m) = <V_zm> / (Phi_i l_o h_o) (scenes.md section 6)."""
    return float(V_zm_m3 / (phi_i * l_o * h_o))


def pick_instants(times_s: Sequence[float], t_start_s: float, t_end_s: float,
                  n: int = 10) -> np.ndarray:
    """Indices of ``n`` non-successive instants spread over [t_start_s, t_end_s].

    Among the snapshots in the window, ``n`` are taken evenly spaced (first and
    last included) such that no two are consecutive snapshots. If the window
    holds fewer than ``2 n - 1`` snapshots, every other snapshot is taken
    (fewer than n) with a warning.
    """
    t = np.asarray(times_s, dtype=float)
    inside = np.flatnonzero((t >= t_start_s) & (t <= t_end_s))
    m = inside.size
    if m == 0:
        return inside
    if m < 2 * n - 1:
        warnings.warn(f"only {m} snapshots in the steady window: using "
                      f"{(m + 1) // 2} non-successive instants instead of {n}", stacklevel=2)
        return inside[::2]
    pos = np.round(np.linspace(0, m - 1, n)).astype(int)
    return inside[pos]
