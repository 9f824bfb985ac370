"""LAMMPS data files of atom_style granular (id type diameter density x y z):
the samples, lattices and beds the scene decks read, and the samples and
fills LIGGGHTS writes back (``write_data``). 16 significant digits, so a file
read back gives the same positions.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .params import ParameterError


#: one atom's line (id type diameter density x y z) and one velocity line (id vx vy vz wx wy wz)
_ATOM_ROW = "%d %d %.16e %.16e %.16e %.16e %.16e"
_VELOCITY_ROW = "%d %.16e %.16e %.16e %.16e %.16e %.16e"


def _rows(row_format: str, table: np.ndarray) -> str:
    """The table's rows, one line each, without a final newline. One %-formatting
    of the whole table (twice as fast as a line at a time); a column that holds
    one value (a density, a fed velocity, zero spins) is formatted once and
    written into the row's format, the same text for a fraction of the cost."""
    table = np.asarray(table, dtype=float)
    specs = row_format.split(" ")
    if len(table):
        first = table[0]
        same = np.all(table == first, axis=0) & np.all(np.signbit(table) == np.signbit(first), axis=0)
        specs = [(spec % first[j]) if same[j] else spec for j, spec in enumerate(specs)]
        table = table[:, ~same]
    return "\n".join([" ".join(specs)] * len(table)) % tuple(table.ravel().tolist())


def write_atoms_data(path, radius, density, pos, box, vel=None, omega=None,
                     ntypes: int = 3, title: str = "sample") -> Path:
    """A LAMMPS data file (atom_style granular: id type diameter density x y z)."""
    path = Path(path)
    n = len(radius)
    lines = [f"LIGGGHTS data file: {title}", "", f"{n} atoms", f"{ntypes} atom types", ""]
    for (lo, hi), ax in zip(box, "xyz"):
        lines.append(f"{lo:.16e} {hi:.16e} {ax}lo {ax}hi")
    lines += ["", "Atoms", ""]
    body = np.column_stack([np.arange(1, n + 1), np.ones(n), 2 * np.asarray(radius),
                            np.broadcast_to(density, (n,)), np.asarray(pos)])
    out = ["\n".join(lines), "\n", _rows(_ATOM_ROW, body), "\n"]
    if vel is not None:
        vel = np.broadcast_to(np.asarray(vel, dtype=float), (n, 3))
        om = np.zeros((n, 3)) if omega is None else np.asarray(omega, dtype=float)
        out.append("\nVelocities\n\n")
        out.append(_rows(_VELOCITY_ROW, np.column_stack([np.arange(1, n + 1), vel, om])))
        out.append("\n")
    path.write_text("".join(out))
    return path


def read_sample(path) -> dict:
    """Atoms of a data file (written by LIGGGHTS write_data or
    :func:`write_atoms_data`): ``{id, type, radius, density, pos (n,3), box}``."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"sample = {str(path)!r}: no such file")
    text = path.read_text().splitlines()
    box = [[0.0, 0.0] for _ in range(3)]
    n = None
    start = None
    for i, line in enumerate(text):
        s = line.split("#")[0].strip()
        if s.endswith(" atoms") and n is None:
            n = int(s.split()[0])
        for k, ax in enumerate("xyz"):
            if s.endswith(f"{ax}lo {ax}hi"):
                lo, hi = s.split()[:2]
                box[k] = [float(lo), float(hi)]
        if s == "Atoms" or s.startswith("Atoms "):
            start = i + 1
            break
    if n is None or start is None:
        raise ParameterError(f"sample = {str(path)!r}: not a LAMMPS data file with Atoms")
    # never half a sample: a run on it would be a run on another bed
    a, end = _whole_section(text, start, n)
    if a is None:
        rows = [tok[:7] for tok in _section_rows(path, text, start, n, "Atoms",
                                                 "an atom has 7 (id type diameter density x y z)")]
        try:
            a = np.array(rows, dtype=float).reshape(-1, 7)
        except ValueError as exc:
            raise ParameterError(f"sample = {str(path)!r}: a non-numeric atom value ({exc})") from None
        end = start
    check_velocities(path, text, n, after=end)
    order = np.argsort(a[:, 0])
    a = a[order]
    return {"id": a[:, 0].astype(int), "type": a[:, 1].astype(int), "radius": a[:, 2] / 2,
            "density": a[:, 3], "pos": a[:, 4:7].copy(), "box": box}



def radius_by_id(sample: dict) -> np.ndarray:
    """The radii of a :func:`read_sample` result indexed by atom id (0 where
    no atom has the id): what a dump's contact, listed by ids, looks up."""
    radius = np.zeros(int(sample["id"].max()) + 1)
    radius[sample["id"].astype(int)] = sample["radius"]
    return radius


def _whole_section(text: list, start: int, n: int):
    """``(table (n, 7), index after it)`` when the section from line ``start``
    is ``n`` whole numeric rows, read by numpy's parser (ten times faster than
    splitting line by line: a cannon's render reads its sample once); ``(None,
    start)`` otherwise, and :func:`_section_rows` says what is wrong."""
    i = start
    while i < len(text) and not text[i].split("#")[0].strip():
        i += 1
    block = text[i:i + n]
    try:
        a = np.loadtxt(block, usecols=range(7), comments="#", ndmin=2)
    except ValueError:
        return None, start
    if a.shape != (n, 7):
        return None, start
    return a, i + n


def _section_rows(path: Path, text: list, start: int, n: int, section: str, fields: str) -> list:
    """The split rows of a data file's section from line ``start``: ``n`` rows
    of at least 7 fields, or a ParameterError naming the file (a file cut
    mid-write by a full disk or a killed copy)."""
    rows = []
    for k, line in enumerate(text[start:], start + 1):
        s = line.split("#")[0].strip()
        if not s:
            if rows:
                break
            continue
        tok = s.split()
        if len(tok) < 7:
            raise ParameterError(f"sample = {str(path)!r}, line {k}: {len(tok)} fields, {fields}: "
                                 "the file is cut short or damaged")
        rows.append(tok)
        if len(rows) == n:
            break
    if len(rows) != n:
        what = "atoms" if section == "Atoms" else "rows"
        raise ParameterError(f"sample = {str(path)!r}: {len(rows)} {what} in its {section} section, its "
                             f"header says {n} atoms: the file is cut short or damaged")
    return rows


def check_velocities(path: Path, text: list, n: int, after: int = 0) -> None:
    """A ``Velocities`` section, when there is one, holds ``n`` whole rows
    (id vx vy vz wx wy wz): LIGGGHTS writes it after the atoms, so a file cut
    short in its second half has whole atoms and half its velocities. The
    section is looked for from line ``after`` (the end of the atoms)."""
    start = next((i + 1 for i, line in enumerate(text[after:], after)
                  if "Velocities" in line and line.split("#")[0].strip() == "Velocities"), None)
    if start is not None and _whole_section(text, start, n)[0] is None:
        _section_rows(path, text, start, n, "Velocities", "a velocity row has 7 (id vx vy vz wx wy wz)")
