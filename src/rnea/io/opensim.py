"""OpenSim tables: ``.mot`` and ``.sto`` files (OpenSim's Storage format, version 1).

A file is a header block, ended by a line ``endheader``::

    walk                 <- a name line
    version=1
    nRows=3              <- data rows
    nColumns=4           <- columns, the time column included
    inDegrees=yes        <- angles (and their rates) in degrees
    endheader
    time<TAB>hip_flexion_r<TAB>knee_angle_r<TAB>ankle_angle_r
    0.00<TAB>10.5<TAB>-3.1<TAB>2.0
    ...

then a tab-separated header row (the time column ``time``, then one column per coordinate,
named as the coordinate) and the rows (any white space between values is accepted). Read,
such a file is an in-memory table (:class:`rnea.io.reader.ArrowSource`) whose columns map
onto the robot's joints by name (coordinates = joint names; see
:func:`rnea.jobs.table.opensim_columns`); ``inDegrees=yes`` converts as ``--degrees`` does.

Written, a table gets OpenSim's names (:func:`opensim_names`): the time column ``time``,
generalized forces (tau, g, c) as ``<joint>_moment`` for a rotational coordinate and
``<joint>_force`` for a translational one, as OpenSim's inverse dynamics tool names them;
positions as ``<joint>``, velocities ``<joint>_u`` and accelerations ``<joint>_dudt`` (the
names of OpenSim's Kinematics analysis); any other column as it is.
"""

from __future__ import annotations

import os
import re

import numpy as np

from ..errors import TrajectoryError

#: Largest OpenSim file read (it is read whole): 1 GiB.
MAX_BYTES = 1 << 30
_GENERALIZED_FORCES = ("tau", "g", "c")
_PER_JOINT = re.compile(r"^(tau|g|c|q|qd|qdd)([1-9][0-9]*)$")


def force_suffix(kind: str) -> str:
    """"force" for a prismatic (translational) joint, "moment" for any other."""
    return "force" if kind == "prismatic" else "moment"


def opensim_names(model, header) -> list[str]:
    """``header``'s per-joint columns (tau1, g1, c1, q1, qd1, qdd1) named as OpenSim does
    (see the module's docstring); other names as they are."""
    out = []
    for c in header:
        m = _PER_JOINT.match(c)
        if not m or int(m.group(2)) > model.n:
            out.append(c)
            continue
        i = int(m.group(2)) - 1
        name, group = model.joint_names[i], m.group(1)
        if group in _GENERALIZED_FORCES:
            out.append(f"{name}_{force_suffix(model.kinds[i])}")
        else:
            out.append({"q": name, "qd": f"{name}_u", "qdd": f"{name}_dudt"}[group])
    if len(set(out)) != len(out):
        raise TrajectoryError("the OpenSim names of the output columns are not distinct "
                              "(write .csv or .parquet instead)")
    return out


def _header_value(key: str, value: str, source, line: int) -> int:
    try:
        n = int(value)
    except ValueError:
        raise TrajectoryError(f"{key}: expected a whole number, got '{value[:40]}'", source,
                              f"line {line}") from None
    if n < 0:
        raise TrajectoryError(f"{key}: expected a whole number >= 0, got {n}", source,
                              f"line {line}")
    return n


def read_opensim(path, source: str):
    """(the table of an OpenSim ``.mot``/``.sto`` file as a pyarrow Table of float64
    columns, its inDegrees), errors as one-line :class:`TrajectoryError` naming the line."""
    import pyarrow as pa

    try:
        if os.path.getsize(path) > MAX_BYTES:
            raise TrajectoryError(f"larger than {MAX_BYTES >> 20} MiB (an OpenSim table is "
                                  "read whole)", source)
        with open(path, "rb") as f:
            text = f.read().decode("utf-8-sig")
    except OSError as exc:
        raise TrajectoryError(f"cannot read: {exc.strerror or exc}", source) from None
    except UnicodeDecodeError as exc:
        raise TrajectoryError(f"cannot read as UTF-8 text ({exc.reason} at byte {exc.start})",
                              source) from None
    lines = text.splitlines()
    in_degrees, n_rows, n_cols, end = False, None, None, None
    for k, raw in enumerate(lines):
        line = raw.strip()
        if line.lower() == "endheader":
            end = k
            break
        key, sep, value = (s.strip() for s in line.partition("="))
        if not sep:
            continue  # the name line, or a comment
        low = key.lower()
        if low == "indegrees":
            if value.lower() not in ("yes", "no"):
                raise TrajectoryError(f"inDegrees: expected yes or no, got '{value[:40]}'",
                                      source, f"line {k + 1}")
            in_degrees = value.lower() == "yes"
        elif low in ("nrows", "datarows"):
            n_rows = _header_value(key, value, source, k + 1)
        elif low in ("ncolumns", "datacolumns"):
            n_cols = _header_value(key, value, source, k + 1)
    if end is None:
        raise TrajectoryError("no 'endheader' line: not an OpenSim .mot/.sto table", source)
    k = end + 1
    while k < len(lines) and not lines[k].strip():
        k += 1
    if k == len(lines):
        raise TrajectoryError("no column names after 'endheader'", source)
    header = [c.strip() for c in (lines[k].split("\t") if "\t" in lines[k]
                                  else lines[k].split())]
    header_line = k + 1
    if n_cols is not None and n_cols != len(header):
        raise TrajectoryError(f"nColumns={n_cols} in the header, but {len(header)} column "
                              "names", source, f"line {header_line}")
    rows, row_lines = [], []
    for j in range(k + 1, len(lines)):
        fields = lines[j].split()
        if not fields:
            continue
        if len(fields) != len(header):
            raise TrajectoryError(f"expected {len(header)} values like the column names, got "
                                  f"{len(fields)}", source, f"line {j + 1}")
        rows.append(fields)
        row_lines.append(j + 1)
    try:
        data = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    except ValueError:
        for r, fields in enumerate(rows):
            for c, v in enumerate(fields):
                try:
                    float(v)
                except ValueError:
                    raise TrajectoryError(f"expected a number, got '{v[:80]}'", source,
                                          f"line {row_lines[r]} (row {r + 1}), column "
                                          f"{header[c]}") from None
        raise
    if n_rows is not None and n_rows != len(rows):
        raise TrajectoryError(f"nRows={n_rows} in the header, but {len(rows)} data rows",
                              source)
    table = pa.Table.from_arrays([pa.array(data[:, c]) for c in range(len(header))],
                                 names=header)
    return table, in_degrees


def header_block(name: str, rows: int, columns: int, in_degrees: bool) -> bytes:
    """The lines before the column names of an OpenSim table, ``endheader`` included."""
    return (f"{name}\nversion=1\nnRows={rows}\nnColumns={columns}\n"
            f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n").encode()


__all__ = ["MAX_BYTES", "force_suffix", "header_block", "opensim_names", "read_opensim"]
