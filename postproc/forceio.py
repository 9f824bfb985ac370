"""Reader of the obstacle's force history (``force.csv`` of ``fix print``, or ``fix ave/time`` text).

Apart from the dump readers (:mod:`postproc.dumpio`): a force history is one
small table, read whole, with its units checked from the column names' suffixes.
A truncated last line (the run was killed while writing) is dropped with a
:class:`~postproc.errors.TruncatedSnapshotWarning`, as in the dump readers.
"""

from __future__ import annotations

import gzip
import os
import re
import warnings
from typing import Optional, Sequence

import numpy as np
import pandas as pd

from .errors import ForceFileError, TruncatedSnapshotWarning

__all__ = ["read_force_series"]

_UNIT_SUFFIX = re.compile(r"^(?P<base>.+?)_(?P<unit>[A-Za-z]+)$")


def read_force_series(path, timestep_s: Optional[float] = None,
                      required: Sequence[str] = ("time_s", "fx_N"),
                      rename: Optional[dict] = None) -> pd.DataFrame:
    """Read the obstacle force history.

    Accepted layouts
    ----------------
    * CSV with a header line (``fix print`` with ``title "time_s,fx_N,fy_N,fz_N"``),
      e.g. ``time_s,fx_N,fy_N,fz_N[,fn_N,ft_N]``.
    * Whitespace text whose header is the last ``#`` comment line before the
      data (``fix ave/time ... file force.txt`` writes
      ``# TimeStep v_fx v_fy ...``; its ``title2`` keyword can set the names
      directly, e.g. ``title2 "# TimeStep fx_N fy_N fz_N"``).

    Column names carry their unit as a suffix (``_s``, ``_N``). If ``time_s``
    is absent but ``TimeStep`` is there, ``time_s = TimeStep * timestep_s``.
    ``rename`` maps file names to these names before the check
    (e.g. ``{"v_fx": "fx_N"}``).

    Returns
    -------
    DataFrame
        Sorted as in the file; ``time_s`` in s, forces in N.

    Raises
    ------
    ForceFileError
        Missing column, a required quantity with another unit suffix
        (e.g. ``fx_kN`` or ``time_ms``: "wrong units"), a bad line in the
        middle of the file, or times that go backwards.

    Warns
    -----
    TruncatedSnapshotWarning
        The last line is incomplete (run killed while writing): it is dropped.
    """
    path = os.fspath(path)
    opener = gzip.open if path.endswith(".gz") else open
    try:
        with opener(path, "rt") as fh:
            text_lines = fh.readlines()
    except (OSError, EOFError) as exc:
        raise ForceFileError(f"cannot read: {exc}", path) from exc
    header = None
    data_start = None
    last_comment = None
    for k, raw in enumerate(text_lines):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            last_comment = s.lstrip("#").strip()
            continue
        toks = re.split(r"[,\s]+", s)
        if _all_numeric(toks):
            if last_comment is None:
                raise ForceFileError("no header line before the data", path, k + 1)
            header = last_comment
            data_start = k
        else:
            header = s
            data_start = k + 1
        break
    if header is None:
        raise ForceFileError("no header and no data", path)
    if "Number-of-rows" in header:
        raise ForceFileError("fix ave/time vector-mode files are not supported "
                             "(write scalar columns, one row per output)", path)
    sep = "," if "," in header else None
    names = [t.strip() for t in (header.split(",") if sep else header.split())]
    if rename:
        names = [rename.get(n, n) for n in names]
    body = [ln for ln in text_lines[data_start:] if ln.strip() and not ln.lstrip().startswith("#")]
    line_numbers = [data_start + 1 + i for i, ln in enumerate(text_lines[data_start:])
                    if ln.strip() and not ln.lstrip().startswith("#")]
    # Truncated last line: wrong field count, or no final newline.
    if body:
        last = body[-1]
        nf = len(last.strip().split(",") if sep else last.split())
        if nf != len(names) or not last.endswith("\n"):
            warnings.warn(f"file {path}, line {line_numbers[-1]}: truncated last line "
                          f"dropped", TruncatedSnapshotWarning, stacklevel=2)
            body = body[:-1]
            line_numbers = line_numbers[:-1]
    rows = []
    for ln, lineno in zip(body, line_numbers):
        toks = [t for t in (ln.strip().split(",") if sep else ln.split())]
        if len(toks) != len(names):
            raise ForceFileError(f"{len(toks)} fields, header has {len(names)} "
                                 f"({', '.join(names)})", path, lineno)
        try:
            rows.append([float(t) for t in toks])
        except ValueError:
            raise ForceFileError(f"non-numeric value in {ln.strip()[:80]!r}", path,
                                 lineno) from None
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(names)),
                      columns=names)
    if "time_s" not in df.columns and "TimeStep" in df.columns and timestep_s is not None:
        df.insert(0, "time_s", df["TimeStep"].to_numpy() * float(timestep_s))
    _check_force_columns(df, required, path)
    if "time_s" in df.columns and df.shape[0] > 1:
        dt = np.diff(df["time_s"].to_numpy())
        if np.any(dt < 0):
            k = int(np.flatnonzero(dt < 0)[0]) + 1
            raise ForceFileError(f"time goes backwards at row {k} "
                                 f"({df['time_s'].iloc[k - 1]} -> {df['time_s'].iloc[k]})",
                                 path, line_numbers[k])
    return df


def _all_numeric(toks) -> bool:
    try:
        [float(t) for t in toks if t != ""]
        return any(t != "" for t in toks)
    except ValueError:
        return False


def _check_force_columns(df: pd.DataFrame, required, path) -> None:
    cols = list(df.columns)
    for req in required:
        if req in cols:
            continue
        m = _UNIT_SUFFIX.match(req)
        if m:
            base = m.group("base")
            other = [c for c in cols if _UNIT_SUFFIX.match(c)
                     and _UNIT_SUFFIX.match(c).group("base") == base]
            if other:
                raise ForceFileError(
                    f"wrong units: expected column {req!r} ({m.group('unit')}), "
                    f"found {', '.join(other)}", path)
        hint = " (TimeStep present: pass timestep_s)" if req == "time_s" and "TimeStep" in cols else ""
        raise ForceFileError(f"missing column {req!r}{hint}; columns: {', '.join(cols)}", path)
