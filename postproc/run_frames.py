"""The per-snapshot analyses of :func:`postproc.run.reduce_run`, fed by the
shared snapshot loop (:mod:`postproc.snapshots`).

Each particle snapshot is first cut once into a :class:`RunFrame`
(:func:`make_run_frame`): the grains of the measurement strip (the X range of
the D_o volumes plus a contact margin), and, for a snapshot of the force
plateau, the dead-zone volume and the ids of the grains in the flow zone. The
analyses then read only that frame:

* :class:`StationVelocity`: the grains' mean velocity at each D_o over the
  force plateau (for the stations' transit lags);
* :class:`StationMeans`: each station's thickness, velocity and Phi profiles,
  wall profile, basal velocity and coordination (grain-grain contacts from
  the dump's ``c_ncontact``, grain-wall contacts counted from the frame's
  geometry, :mod:`postproc.wall_contacts`), over its own window (the plateau
  moved earlier by its lag);
* :class:`DeadZoneSeries`: the dead-zone volume per plateau snapshot;
* :class:`ResidenceTimes`: how long grains stay in the flow zone;
* :class:`ContactDurations`: contact lifetimes and states (contact dumps).

A frame holds the strip's rows only, so the plateau's frames can be kept by
the first pass and replayed to the second (:func:`postproc.snapshots.run_analyses`)
without reading those files again. Row order is the snapshot's, so every sum
is made in the same order as on the whole snapshot.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .contacts import IntervalTracker, count_by_state, pair_keys
from .dumpio import rename_columns
from .granular import (PhiAccumulator, SliceAccumulator, basal_velocity_vs_distance,
                       dead_zone_shape, dead_zone_volume, flow_thickness)
from .snapshots import GUARD_S, Analysis
from .wall_contacts import DeckWallError

__all__ = ["RunFrame", "StripGeometry", "make_run_frame", "StationVelocity", "StationMeans",
           "DeadZoneSeries", "ResidenceTimes", "ContactDurations"]

#: Z half-band (m) of the wall volumes (dz = 0.4 cm at the side wall z = 0)
WALL_BAND_M = 0.004


@dataclass
class StripGeometry:
    """Where the stations' grains are: the X range of the volumes and the Z
    band of the centre volumes, each widened by a contact margin (m)."""
    xmin_m: float
    xmax_m: float
    zlo_centre_m: float
    zhi_centre_m: float
    margin_m: float

    @classmethod
    def of(cls, vols, z_centre_m: float, R_m: float) -> "StripGeometry":
        # grains within a diameter (plus 10 %) of a volume may touch one inside it
        return cls(min(v.lo[0] for v in vols), max(v.hi[0] for v in vols),
                   z_centre_m - 0.02, z_centre_m + 0.02, 2 * R_m * 1.1 + 1e-9)


@dataclass
class RunFrame:
    """One particle snapshot as the reduction reads it (SI units).

    ``pos``, ``vel``, ``rad``, ``ncont``: the grains of the strip (rows in
    the snapshot's order; ``ncont``, the grain-grain contact count, None when
    the dump has no contact count); ``nwall``: each one's contacts with the
    walls and obstacle at the snapshot's step (None when the walls are unknown);
    ``centre``: which of them are in the centre volumes' Z band;
    ``dead_zone_m3`` and ``zone_ids``: the dead-zone volume and the ids in the
    flow zone, for a snapshot of the force plateau only (else None).
    """
    pos: np.ndarray
    vel: np.ndarray
    rad: np.ndarray
    ncont: Optional[np.ndarray]
    centre: np.ndarray
    dead_zone_m3: Optional[float] = None
    dead_zone_shape_m: Optional[tuple] = None      # (height, length) of the dead zone
    zone_ids: Optional[np.ndarray] = None
    nwall: Optional[np.ndarray] = None

    @property
    def nbytes(self) -> int:
        """Memory (bytes) of its arrays: what keeping it for a replay costs."""
        return sum(a.nbytes for a in (self.pos, self.vel, self.rad, self.ncont, self.centre,
                                      self.zone_ids, self.nwall) if a is not None)


def make_run_frame(t_s: float, snap, cfg, geo: StripGeometry, t0_s: float,
                   walls=None) -> RunFrame:
    """Cut one snapshot into its :class:`RunFrame` (``cfg``: a run.RunConfig;
    ``t0_s``: start of the force plateau; ``walls``: the run's
    :class:`postproc.wall_contacts.DeckWalls`, or None)."""
    pos = snap.cols("x", "y", "z")
    near = (pos[:, 0] >= geo.xmin_m - geo.margin_m) & (pos[:, 0] < geo.xmax_m + geo.margin_m)
    npos = pos[near]
    centre = (npos[:, 2] >= geo.zlo_centre_m - geo.margin_m) & (npos[:, 2] < geo.zhi_centre_m + geo.margin_m)
    vel, rad = snap.cols("vx", "vy", "vz"), snap["radius"]
    ncont = snap[cfg.ncontact_column][near] if cfg.ncontact_column in snap else None
    fr = RunFrame(npos, vel[near], rad[near], ncont, centre)
    if walls is not None:           # at the snapshot's step: a moving mesh is where it is then
        try:
            fr.nwall = walls.contacts(npos, fr.rad, snap.timestep).astype(np.int16)
        except DeckWallError as exc:   # a step the deck cannot place: no Z (reduce_run says why)
            walls.unplaced[int(snap.timestep)] = str(exc)
    if t_s >= t0_s - GUARD_S:      # the dead zone and residence are of the plateau itself
        fr.dead_zone_m3 = dead_zone_volume(pos, vel, rad, cfg.x_face,
                                           cfg.z_centre - cfg.l_o / 2, cfg.z_centre + cfg.l_o / 2,
                                           upstream_extent=cfg.dead_zone_extent, v_max=cfg.v_dead,
                                           direction=cfg.direction)
        fr.dead_zone_shape_m = dead_zone_shape(pos, vel, rad, cfg.x_face,
                                               cfg.z_centre - cfg.l_o / 2, cfg.z_centre + cfg.l_o / 2,
                                               upstream_extent=cfg.dead_zone_extent, v_max=cfg.v_dead,
                                               direction=cfg.direction, base_y=cfg.base_y)
        Dg = cfg.direction * (cfg.x_face - pos[:, 0])
        fr.zone_ids = snap["id"][(Dg >= 0) & (Dg < cfg.dead_zone_extent)]
    return fr


class StationVelocity(Analysis):
    """Sum and count of the grains' velocity along the flow (m/s) in each
    centre volume, over the snapshots fed (the force plateau)."""

    def __init__(self, vols, direction: int):
        self.vols, self.direction = vols, direction

    def prepare(self) -> None:
        self.u_sum = np.zeros(len(self.vols))
        self.n = np.zeros(len(self.vols))

    def frame(self, t_s: float, fr: RunFrame) -> None:
        cpos, cu = fr.pos[fr.centre], self.direction * fr.vel[fr.centre, 0]
        for k, v in enumerate(self.vols):
            inside = v.contains(cpos)
            self.u_sum[k] += cu[inside].sum()
            self.n[k] += inside.sum()

    def conclude(self) -> np.ndarray:
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.u_sum / self.n


class StationMeans(Analysis):
    """Every station's accumulators over its window ``[t0 - lag, t1 - lag]``."""

    def __init__(self, cfg, grid, vols, wvols, lag_s, t0_s: float, t1_s: float, geo: StripGeometry):
        self.cfg, self.grid, self.vols, self.wvols = cfg, grid, vols, wvols
        self.lag_s, self.t0_s, self.t1_s, self.geo = lag_s, t0_s, t1_s, geo

    def prepare(self) -> None:
        cfg, nD = self.cfg, self.grid.size
        self.prof = [SliceAccumulator(v, cfg.profile_dy) for v in self.vols]
        self.wprof = [SliceAccumulator(v, cfg.profile_dy) for v in self.wvols]
        self.phis = [PhiAccumulator(v, cfg.phi_dy) for v in self.vols]
        # z_sum, z_n: grain-grain contact ends (c_ncontact) and grains; zw_sum, zw_n: the
        # same grains' wall contacts (Z = (z_sum + zw_sum) / z_n when both are counted)
        for name in ("h_sum", "h_sq", "h_n", "hw_sum", "hw_n", "z_sum", "z_n", "zw_sum", "zw_n",
                     "ub_sum", "ub_n", "ugrain_sum", "ugrain_n"):
            setattr(self, name, np.zeros(nD))     # h_sq: for the thickness' standard error
        self.n_station = np.zeros(nD, dtype=int)

    def frame(self, ts: float, fr: RunFrame) -> None:
        cfg = self.cfg
        cpos, cvel, crad = fr.pos[fr.centre], fr.vel[fr.centre], fr.rad[fr.centre]
        ncont = fr.ncont[fr.centre] if fr.ncont is not None else None
        nwall = fr.nwall[fr.centre] if fr.nwall is not None else None
        active = (ts >= self.t0_s - self.lag_s - GUARD_S) & (ts <= self.t1_s - self.lag_s + GUARD_S)
        self.n_station += active
        for k, v in enumerate(self.vols):
            if not active[k]:
                continue
            h = flow_thickness(cpos, crad, v, base_y=cfg.base_y, surface=cfg.surface)
            if np.isfinite(h):
                self.h_sum[k] += h
                self.h_sq[k] += h * h
                self.h_n[k] += 1
            self.prof[k].add(cpos, cvel)
            self.phis[k].add(cpos, crad)
            inside = v.contains(cpos)
            self.ugrain_sum[k] += cfg.direction * cvel[inside, 0].sum()
            self.ugrain_n[k] += inside.sum()
            if ncont is not None:
                self.z_sum[k] += ncont[inside].sum()
                self.z_n[k] += inside.sum()
            if nwall is not None:
                self.zw_sum[k] += nwall[inside].sum()
                self.zw_n[k] += inside.sum()
        wstrip = fr.pos[:, 2] < WALL_BAND_M + 1e-9
        wnear = fr.pos[:, 2] < WALL_BAND_M + self.geo.margin_m     # with the neighbours, for contacts
        for k, v in enumerate(self.wvols):
            if active[k]:
                self.wprof[k].add(fr.pos[wstrip], fr.vel[wstrip])
                hw = flow_thickness(fr.pos[wnear], fr.rad[wnear], v, base_y=cfg.base_y,
                                    surface=cfg.surface)
                if np.isfinite(hw):
                    self.hw_sum[k] += hw
                    self.hw_n[k] += 1
        s, c = basal_velocity_vs_distance(cpos, cvel, cfg.x_face, self.grid, cfg.z_centre,
                                          base_y=cfg.base_y, direction=cfg.direction)
        self.ub_sum += s * active
        self.ub_n += c * active

    def conclude(self) -> "StationMeans":
        return self


class DeadZoneSeries(Analysis):
    """Times (s), dead-zone volumes (m^3) and (height, length) (m) of the plateau's snapshots."""

    def prepare(self) -> None:
        self.times_s, self.volumes_m3, self.shapes_m = [], [], []

    def frame(self, ts: float, fr: RunFrame) -> None:
        if fr.dead_zone_m3 is not None:
            self.times_s.append(ts)
            self.volumes_m3.append(fr.dead_zone_m3)
            self.shapes_m.append(fr.dead_zone_shape_m or (float("nan"), float("nan")))

    def conclude(self) -> tuple:
        return self.times_s, self.volumes_m3, self.shapes_m


class ResidenceTimes(Analysis):
    """How long grains stay in the flow zone over the plateau (IntervalTracker summary)."""

    def prepare(self) -> None:
        self.tracker = IntervalTracker()

    def frame(self, ts: float, fr: RunFrame) -> None:
        if fr.zone_ids is not None:
            self.tracker.update(fr.zone_ids, ts)

    def conclude(self) -> dict:
        return self.tracker.summary()


class ContactDurations(Analysis):
    """Contact lifetimes and per-state counts of the ``dump local`` contact
    files; ``columns`` maps the dump's columns to ``id1``, ``id2`` [, ``state``]."""

    def __init__(self, columns: dict):
        self.cols = dict(columns)
        self.inv = {v: k for k, v in self.cols.items()}
        self.required = tuple([self.cols["id1"], self.cols["id2"]]
                              + ([self.cols["state"]] if "state" in self.cols else []))

    def prepare(self) -> None:
        self.tracker = IntervalTracker()
        self.state_tot: dict = {}
        self.n = 0

    def frame(self, ts: float, snap) -> None:
        snap = rename_columns(snap, self.inv)
        self.tracker.update(pair_keys(snap["id1"], snap["id2"]), ts)
        if "state" in self.cols:
            for s_, c_ in count_by_state(snap["state"]).items():
                self.state_tot[s_] = self.state_tot.get(s_, 0) + c_
        self.n += 1

    def conclude(self) -> tuple:
        return self.n, self.tracker.summary(), self.state_tot
