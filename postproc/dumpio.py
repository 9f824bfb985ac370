"""Streaming readers for LIGGGHTS outputs: ``dump custom`` and ``dump local``.

The force history's reader is :mod:`postproc.forceio`, the names of the
``pair/gran/local`` columns :mod:`postproc.gran_local`; both are importable from
here too, where the callers have always imported them.

Why a reader of our own
-----------------------
Candidates checked on PyPI before writing this one:

* ``pizza.py`` (the LAMMPS/LIGGGHTS "dump" tool, packaged by LPP): Python-2
  era, and its ``dump`` class reads every snapshot into memory before use.
* ``lammpsio`` (maintained, 0.9/0.10): streams snapshots, but only keeps a fixed
  set of per-atom fields (id, type, position, velocity, image, charge, mass):
  ``radius``, ``omegax..z`` and ``c_*`` compute columns are dropped; it parses
  atom by atom in pure Python (slow for 140 000 grains), has no ``dump local``
  support and no handling of a truncated last snapshot.
* ``LIGGGHTSER`` (2020, unmaintained): loads a whole file into a dict.
* MDAnalysis / OVITO: large dependencies for one text format; neither reads
  ``dump local`` contact files with arbitrary ``c_ID[N]`` columns.

None fits, so this module is a small reader (one state machine, pandas' C
parser for the numeric block). Memory is one snapshot at a time: the readers
are generators, and nothing is kept from one snapshot to the next.

Formats
-------
``dump custom`` (LAMMPS/LIGGGHTS text, optionally gzip-compressed, ``.gz``)::

    ITEM: TIMESTEP
    1000
    ITEM: NUMBER OF ATOMS
    2
    ITEM: BOX BOUNDS pp pp ff
    0 2 ...
    ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz c_ncontact
    1 1 0.0025 ...

``dump local`` (same framing, ``ITEM: NUMBER OF ENTRIES`` and
``ITEM: ENTRIES c_pl[1] c_pl[2] ...``; a ``dump_modify label LBL`` turns both
``ENTRIES`` into ``LBL``). The optional ``ITEM: UNITS`` and ``ITEM: TIME``
sections (``dump_modify units yes`` / ``time yes``) are read; a UNITS value
other than the expected one (``"si"`` by default) is an error.

Column names are those of the ``ITEM: ATOMS``/``ITEM: ENTRIES`` header, verbatim.
All values are parsed as float64 (ids and types are exact in float64 up to
2**53); :meth:`Snapshot.frame` gives a pandas frame with ``id``/``type``-like
columns cast back to int64.

Bad files
---------
* A last snapshot cut short (the run was killed while writing, or the gzip
  stream ends early) is skipped with a :class:`TruncatedSnapshotWarning`; the
  snapshots before it are yielded normally.
* Anything else (a line with the wrong number of fields, a non-numeric value,
  an ``ITEM:`` line inside a data block, a missing required column, a wrong
  UNITS header) raises :class:`DumpFormatError` naming the file, the snapshot
  index, the timestep and the line.
"""

from __future__ import annotations

import glob
import gzip
import io
import os
import re
import warnings
import zlib
from dataclasses import dataclass, field
from itertools import islice
from typing import Iterable, Iterator, Optional, Sequence

import numpy as np
import pandas as pd

from .errors import DumpFormatError, TruncatedSnapshotWarning
from .forceio import read_force_series
from .gran_local import gran_local_column_names

__all__ = [
    "Snapshot",
    "iter_dump",
    "iter_dump_series",
    "find_dump_files",
    "dump_files_by_step",
    "read_force_series",
    "gran_local_column_names",
    "rename_columns",
    "INTEGER_COLUMNS",
]

#: Columns cast to int64 by :meth:`Snapshot.frame`.
INTEGER_COLUMNS = ("id", "type", "mol", "ix", "iy", "iz", "id_multisphere")


@dataclass
class Snapshot:
    """One snapshot of a dump file.

    Attributes
    ----------
    path : str
        File it came from.
    index : int
        0-based index of the snapshot within that file.
    timestep : int
        ``ITEM: TIMESTEP`` value (simulation step count, dimensionless).
    kind : str
        ``"atoms"`` for ``dump custom``, ``"local"`` for ``dump local``.
    columns : list of str
        Column names from the data header.
    data : ndarray, shape (n, len(columns)), float64
        The numeric block, in file order (unsorted).
    box_bounds : ndarray, shape (3, 2) or (3, 3)
        Box bounds in m (lo, hi[, tilt]) for X, Y, Z.
    boundary : tuple of str
        Boundary flags from the BOX BOUNDS header (e.g. ``("pp", "pp", "ff")``).
    time : float or None
        ``ITEM: TIME`` value in s, when the dump carries one.
    units : str or None
        ``ITEM: UNITS`` value, when the dump carries one.
    label : str
        The section label (``ATOMS``, ``ENTRIES`` or a ``dump_modify label``).
    """

    path: str
    index: int
    timestep: int
    kind: str
    columns: list
    data: np.ndarray
    box_bounds: np.ndarray
    boundary: tuple = ()
    time: Optional[float] = None
    units: Optional[str] = None
    label: str = "ATOMS"
    _colindex: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self._colindex = {c: i for i, c in enumerate(self.columns)}

    @property
    def n(self) -> int:
        """Number of rows (atoms or local entries)."""
        return int(self.data.shape[0])

    def __contains__(self, name: str) -> bool:
        return name in self._colindex

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` as a float64 view of :attr:`data`."""
        try:
            return self.data[:, self._colindex[name]]
        except KeyError:
            raise DumpFormatError(
                f"no column {name!r} (columns: {' '.join(self.columns)})",
                self.path, self.index, self.timestep) from None

    def cols(self, *names: str) -> np.ndarray:
        """Columns ``names`` stacked as an (n, len(names)) array."""
        return np.column_stack([self[c] for c in names]) if names else self.data[:, :0]

    def time_s(self, timestep_s: Optional[float] = None) -> float:
        """Physical time in s: ``ITEM: TIME`` if present, else timestep * timestep_s."""
        if self.time is not None:
            return float(self.time)
        if timestep_s is None:
            raise DumpFormatError("no ITEM: TIME in the dump and no time step given",
                                  self.path, self.index, self.timestep)
        return self.timestep * float(timestep_s)

    def frame(self) -> pd.DataFrame:
        """The snapshot as a DataFrame (integer-like columns cast to int64)."""
        df = pd.DataFrame(self.data, columns=self.columns, copy=False)
        for c in INTEGER_COLUMNS:
            if c in self._colindex:
                df[c] = df[c].astype(np.int64)
        return df

    def require(self, names: Iterable[str]) -> None:
        """Raise :class:`DumpFormatError` if any of ``names`` is missing."""
        missing = [c for c in names if c not in self._colindex]
        if missing:
            raise DumpFormatError(
                f"missing column(s) {', '.join(missing)}; header has: {' '.join(self.columns)}",
                self.path, self.index, self.timestep)


# --------------------------------------------------------------------------- #
# dump custom / dump local
# --------------------------------------------------------------------------- #

class _Truncated(Exception):
    """Internal: end of file inside a snapshot."""


class _LineReader:
    """Binary line reader with a line counter; gzip EOF errors become EOF."""

    def __init__(self, fh, path):
        self.fh = fh
        self.path = path
        self.lineno = 0          # number of lines consumed so far
        self.eof_error = None    # message when the compressed stream was cut

    def readline(self) -> bytes:
        try:
            line = self.fh.readline()
        except EOFError as exc:                      # gzip stream cut short
            self.eof_error = str(exc)
            return b""
        if line:
            self.lineno += 1
        return line

    def readlines(self, n: int) -> list:
        try:
            lines = list(islice(self.fh, n))
        except EOFError as exc:
            # A gzip member cut inside a data block: the snapshot is incomplete.
            self.eof_error = str(exc)
            raise _Truncated(f"compressed stream ends early ({exc})") from None
        self.lineno += len(lines)
        return lines


def _open_binary(path):
    path = os.fspath(path)
    if path.endswith(".gz"):
        return gzip.open(path, "rb")
    return open(path, "rb")


def iter_dump(path, required: Sequence[str] = (), units: Optional[str] = "si",
              ) -> Iterator[Snapshot]:
    """Yield the snapshots of one ``dump custom`` or ``dump local`` file, one at a time.

    Parameters
    ----------
    path : path-like
        Text dump, or gzip-compressed if the name ends in ``.gz``.
    required : sequence of str
        Column names every snapshot must have (else :class:`DumpFormatError`).
    units : str or None
        Expected ``ITEM: UNITS`` value when the dump has that section
        (``dump_modify units yes``); ``None`` accepts any. A dump without the
        section is accepted (LIGGGHTS does not write it by default) and is
        taken to be in SI units (m, m/s, rad/s, N).

    Yields
    ------
    Snapshot
        Memory use is that of one snapshot.

    Raises
    ------
    DumpFormatError
        For malformed content (naming file, snapshot, timestep and line).

    Warns
    -----
    TruncatedSnapshotWarning
        When the last snapshot is incomplete; it is skipped.
    """
    path = os.fspath(path)
    try:
        fh = _open_binary(path)
    except OSError as exc:
        raise DumpFormatError(f"cannot open: {exc}", path) from exc
    with fh:
        reader = _LineReader(fh, path)
        index = 0
        while True:
            try:
                snap = _read_snapshot(reader, path, index, units)
            except _Truncated as exc:
                warnings.warn(
                    f"file {path}, snapshot #{index}: truncated snapshot skipped ({exc})",
                    TruncatedSnapshotWarning, stacklevel=2)
                return
            except (zlib.error, gzip.BadGzipFile) as exc:
                raise DumpFormatError(f"corrupt compressed data ({exc})", path, index,
                                      line=reader.lineno) from exc
            if snap is None:
                return
            if required:
                snap.require(required)
            yield snap
            index += 1


def _item(line: bytes) -> Optional[str]:
    s = line.strip()
    if s.startswith(b"ITEM:"):
        return s[5:].strip().decode("ascii", "replace")
    return None


def _read_value_line(reader: _LineReader, what: str, path, index, timestep) -> bytes:
    line = reader.readline()
    if not line:
        raise _Truncated(f"end of file while reading {what}")
    if line.lstrip().startswith(b"ITEM:"):
        raise DumpFormatError(f"expected a value for {what}, got {line.strip()!r}",
                              path, index, timestep, reader.lineno)
    return line


def _read_snapshot(reader: _LineReader, path, index, units_expected) -> Optional[Snapshot]:
    """Read one snapshot; None at a clean end of file."""
    timestep = None
    time = None
    units = None
    natoms = None
    label = None           # ATOMS for dump custom, else the NUMBER OF <label>
    box = None
    boundary = ()
    started = False
    while True:
        line = reader.readline()
        if not line:
            if started:
                raise _Truncated("end of file inside the snapshot header")
            if reader.eof_error:
                # The gzip stream ended before its end marker, between snapshots.
                warnings.warn(f"file {path}: compressed stream ends early after "
                              f"snapshot #{index - 1} ({reader.eof_error})",
                              TruncatedSnapshotWarning, stacklevel=3)
            return None
        if not line.strip():
            continue
        item = _item(line)
        if item is None:
            raise DumpFormatError(f"expected an 'ITEM:' line, got {line.strip()[:80]!r}",
                                  path, index, timestep, reader.lineno)
        started = True
        if item == "TIMESTEP":
            v = _read_value_line(reader, "TIMESTEP", path, index, timestep)
            try:
                timestep = int(v.split()[0])
            except (ValueError, IndexError):
                raise DumpFormatError(f"bad TIMESTEP value {v.strip()!r}", path, index,
                                      None, reader.lineno) from None
        elif item == "UNITS":
            units = _read_value_line(reader, "UNITS", path, index, timestep).strip().decode()
            if units_expected is not None and units.lower() != units_expected.lower():
                raise DumpFormatError(
                    f"wrong units header: ITEM: UNITS is {units!r}, expected {units_expected!r}",
                    path, index, timestep, reader.lineno)
        elif item == "TIME":
            v = _read_value_line(reader, "TIME", path, index, timestep)
            try:
                time = float(v.split()[0])
            except (ValueError, IndexError):
                raise DumpFormatError(f"bad TIME value {v.strip()!r}", path, index,
                                      timestep, reader.lineno) from None
        elif item.startswith("NUMBER OF "):
            label = item[len("NUMBER OF "):].strip()
            v = _read_value_line(reader, item, path, index, timestep)
            try:
                natoms = int(v.split()[0])
            except (ValueError, IndexError):
                raise DumpFormatError(f"bad {item} value {v.strip()!r}", path, index,
                                      timestep, reader.lineno) from None
            if natoms < 0:
                raise DumpFormatError(f"negative {item}", path, index, timestep,
                                      reader.lineno)
        elif item.startswith("BOX BOUNDS"):
            toks = item.split()[2:]
            triclinic = toks[:3] == ["xy", "xz", "yz"]
            boundary = tuple(toks[3:] if triclinic else toks)
            rows = []
            for k in range(3):
                v = _read_value_line(reader, "BOX BOUNDS", path, index, timestep)
                try:
                    rows.append([float(t) for t in v.split()])
                except ValueError:
                    raise DumpFormatError(f"bad BOX BOUNDS line {v.strip()!r}", path,
                                          index, timestep, reader.lineno) from None
            ncol = 3 if triclinic else 2
            if any(len(r) != ncol for r in rows):
                raise DumpFormatError(f"BOX BOUNDS lines must have {ncol} values", path,
                                      index, timestep, reader.lineno)
            box = np.array(rows, dtype=float)
        else:
            # The data header: ITEM: ATOMS cols / ITEM: ENTRIES cols / ITEM: <label> cols
            head, _, rest = item.partition(" ")
            if label is None or head != label:
                raise DumpFormatError(
                    f"unexpected section 'ITEM: {item[:60]}' (before NUMBER OF ... or "
                    f"with another label)", path, index, timestep, reader.lineno)
            if timestep is None:
                raise DumpFormatError("snapshot has no ITEM: TIMESTEP", path, index,
                                      None, reader.lineno)
            columns = rest.split()
            if not columns:
                raise DumpFormatError(f"ITEM: {head} header names no columns", path,
                                      index, timestep, reader.lineno)
            if len(set(columns)) != len(columns):
                raise DumpFormatError(f"duplicate column names in header: {rest}", path,
                                      index, timestep, reader.lineno)
            if box is None:
                box = np.full((3, 2), np.nan)
            first_line = reader.lineno + 1
            data = _read_block(reader, natoms, columns, path, index, timestep, first_line)
            return Snapshot(path=str(path), index=index, timestep=timestep,
                            kind="atoms" if label == "ATOMS" else "local",
                            columns=columns, data=data, box_bounds=box,
                            boundary=boundary, time=time, units=units, label=label)


#: Data lines parsed per chunk: bounds the transient memory of a snapshot to
#: its float64 array plus about this many lines of text.
CHUNK_LINES = 16384


def _read_block(reader, n, columns, path, index, timestep, first_line) -> np.ndarray:
    ncol = len(columns)
    data = np.empty((n, ncol), dtype=np.float64)
    done = 0
    while done < n:
        m = min(CHUNK_LINES, n - done)
        lines = reader.readlines(m)
        if len(lines) < m:
            raise _Truncated(f"{done + len(lines)} of {n} data lines present")
        data[done:done + m] = _parse_lines(lines, ncol, columns, path, index, timestep,
                                           first_line + done)
        done += m
    return data


def _parse_lines(lines, ncol, columns, path, index, timestep, first_line):
    if not lines[-1].endswith(b"\n"):
        # A line without its newline can only be the file's last: a write cut
        # mid-line (possibly between two digits), so the snapshot is incomplete.
        raise _Truncated("last data line is cut short (no end of line)")
    for k, ln in enumerate(lines):
        # Cheap guard against a new snapshot starting inside the block.
        if ln[:5] == b"ITEM:":
            raise DumpFormatError(
                "header declares more rows: a new 'ITEM:' section starts at this line",
                path, index, timestep, first_line + k)
    n = len(lines)
    buf = io.BytesIO(b"".join(lines))
    try:
        df = pd.read_csv(buf, sep=r"\s+", header=None, names=range(ncol), index_col=False,
                         dtype=np.float64, engine="c", na_filter=True)
    except (ValueError, pd.errors.ParserError) as exc:
        bad = _find_bad_line(lines, ncol)
        if bad is not None:
            k, msg = bad
            raise DumpFormatError(msg, path, index, timestep, first_line + k) from None
        raise DumpFormatError(f"cannot parse data block ({exc})", path, index,
                              timestep) from None
    data = df.to_numpy(dtype=np.float64, copy=False)
    if data.shape != (n, ncol):
        bad = _find_bad_line(lines, ncol)
        k, msg = bad if bad else (0, f"parsed shape {data.shape}, expected {(n, ncol)}")
        raise DumpFormatError(msg, path, index, timestep, first_line + k)
    nan_rows = np.flatnonzero(np.isnan(data).any(axis=1))
    if nan_rows.size:
        # NaN may be a literal 'nan' written by a blown-up run (kept), or a short line.
        for k in nan_rows:
            nf = len(lines[k].split())
            if nf != ncol:
                raise DumpFormatError(
                    f"data line has {nf} fields, the header declares {ncol} "
                    f"({' '.join(columns)})", path, index, timestep, first_line + int(k))
    return data


def _find_bad_line(lines, ncol):
    for k, ln in enumerate(lines):
        toks = ln.split()
        if len(toks) != ncol:
            return k, f"data line has {len(toks)} fields, the header declares {ncol}"
        try:
            [float(t) for t in toks]
        except ValueError:
            return k, f"non-numeric value in data line {ln.strip()[:80]!r}"
    return None


_NUM_RE = re.compile(r"(\d+)(?=\D*$)")


def _series_key(path: str):
    """Sort key: the last integer in the file name (the ``*`` of a LIGGGHTS dump)."""
    name = os.path.basename(path)
    for suffix in (".gz",):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
    m = re.findall(r"\d+", name)
    return (int(m[-1]) if m else -1, name)


def find_dump_files(directory, stem: str) -> list:
    """Dump files ``stem.*.txt`` / ``stem.*.txt.gz`` (and ``stem.txt[.gz]``) in ``directory``.

    Sorted by the integer the ``*`` stands for (the timestep), not as strings.
    """
    d = os.fspath(directory)
    pats = [f"{stem}.*.txt", f"{stem}.*.txt.gz", f"{stem}.txt", f"{stem}.txt.gz",
            f"{stem}*.dump", f"{stem}*.dump.gz", f"{stem}.*.liggghts", f"{stem}.*.lammpstrj"]
    found = set()
    for p in pats:
        found.update(glob.glob(os.path.join(glob.escape(d), p)))
    return sorted(found, key=_series_key)


def dump_files_by_step(directory, stem: str) -> dict:
    """:func:`find_dump_files` as {timestep: path} (the integer the ``*`` stands for)."""
    return {_series_key(f)[0]: f for f in find_dump_files(directory, stem)}


def iter_dump_series(paths: Iterable, required: Sequence[str] = (),
                     units: Optional[str] = "si") -> Iterator[Snapshot]:
    """Chain :func:`iter_dump` over several files (e.g. one file per timestep).

    ``paths`` is used in the given order (use :func:`find_dump_files` for the
    numeric order of a ``particles.*.txt`` series). Truncation is handled per
    file: a truncated last snapshot of one file is skipped with a warning and
    the series goes on with the next file.
    """
    for p in paths:
        yield from iter_dump(p, required=required, units=units)


def rename_columns(snap: Snapshot, mapping: dict) -> Snapshot:
    """Return ``snap`` with its columns renamed through ``mapping`` (data shared)."""
    cols = [mapping.get(c, c) for c in snap.columns]
    return Snapshot(path=snap.path, index=snap.index, timestep=snap.timestep,
                    kind=snap.kind, columns=cols, data=snap.data,
                    box_bounds=snap.box_bounds, boundary=snap.boundary, time=snap.time,
                    units=snap.units, label=snap.label)
