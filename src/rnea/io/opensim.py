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
named as the coordinate) and the rows (any white space between values is accepted; the
numbers as in a CSV table). Read, such a file is streamed in chunks as a CSV table is
(:class:`rnea.io.reader.TableReader`: memory bounded by a chunk), whose columns map
onto the robot's joints by name (coordinates = joint names; see
:func:`rnea.jobs.table.opensim_columns`); ``inDegrees=yes`` converts as ``degrees=True`` does.

Written, a table gets OpenSim's names (:func:`opensim_names`): the time column ``time``,
generalized forces (tau, g, c) as ``<joint>_moment`` for a rotational coordinate and
``<joint>_force`` for a translational one, as OpenSim's inverse dynamics tool names them;
positions as ``<joint>``, velocities ``<joint>_u`` and accelerations ``<joint>_dudt`` (the
names of OpenSim's Kinematics analysis); any other column as it is.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import TrajectoryError

_GENERALIZED_FORCES = ("tau", "g", "c")
_PER_JOINT = re.compile(r"^(tau|g|c|q|qd|qdd)([1-9][0-9]*)$")


def force_suffix(kind: str) -> str:
    """ "force" for a prismatic (translational) joint, "moment" for any other."""
    return "force" if kind == "prismatic" else "moment"


def opensim_names(model, header) -> list[str]:
    """``header``'s per-joint columns (tau1, g1, c1, q1, qd1, qdd1) named as OpenSim does
    (see the module's docstring); other names as they are. Mimic or ball joints: the index
    counts the independent joints (:func:`rnea.io.columns.user_joints`)."""
    from .columns import user_joints

    joints = user_joints(model)
    out = []
    for c in header:
        m = _PER_JOINT.match(c)
        if not m or int(m.group(2)) > len(joints):
            out.append(c)
            continue
        name, _, _, k = joints[int(m.group(2)) - 1]
        group = m.group(1)
        if group in _GENERALIZED_FORCES:
            out.append(f"{name}_{force_suffix(model.kinds[k])}")
        else:
            out.append({"q": name, "qd": f"{name}_u", "qdd": f"{name}_dudt"}[group])
    if len(set(out)) != len(out):
        raise TrajectoryError(
            "the OpenSim names of the output columns are not distinct "
            "(write .csv or .parquet instead)"
        )
    return out


def _header_value(key: str, value: str, source, line: int) -> int:
    try:
        n = int(value)
    except ValueError:
        raise TrajectoryError(
            f"{key}: expected a whole number, got '{value[:40]}'", source, f"line {line}"
        ) from None
    if n < 0:
        raise TrajectoryError(
            f"{key}: expected a whole number >= 0, got {n}", source, f"line {line}"
        )
    return n


@dataclass(frozen=True)
class Layout:
    """Where an OpenSim file's data are: ``header`` the column names, ``in_degrees``,
    ``rows`` the header's nRows (None without one), ``offset`` the byte where the data
    rows begin and ``line`` the line number of the first of them."""

    header: list
    in_degrees: bool
    rows: int | None
    offset: int
    line: int


def read_layout(path, source: str, max_line: int) -> Layout:
    """The header block and the column names of the OpenSim file at ``path`` (the lines up
    to the column names, each at most ``max_line`` bytes), as a :class:`Layout`; errors as
    one-line :class:`TrajectoryError` naming the line. The data rows are not read: the
    table reader streams them (:class:`rnea.io.reader.TableReader`)."""
    in_degrees, n_rows, n_cols = False, None, None
    try:
        with open(path, "rb") as f:
            k, ended, header = 0, False, None
            while header is None:
                raw = f.readline(max_line + 1)
                k += 1
                if len(raw) > max_line:
                    raise TrajectoryError(
                        f"line longer than {max_line} bytes (the limit for a header line)",
                        source,
                        f"line {k}",
                    )
                if not raw:
                    if not ended:
                        raise TrajectoryError(
                            "no 'endheader' line: not an OpenSim .mot/.sto table", source
                        )
                    raise TrajectoryError("no column names after 'endheader'", source)
                try:
                    line = raw.decode("utf-8-sig" if k == 1 else "utf-8").strip()
                except UnicodeDecodeError as exc:
                    raise TrajectoryError(
                        f"cannot read as UTF-8 text ({exc.reason})", source, f"line {k}"
                    ) from None
                if ended:
                    if line:
                        header = [
                            c.strip() for c in (line.split("\t") if "\t" in line else line.split())
                        ]
                    continue
                if line.lower() == "endheader":
                    ended = True
                    continue
                key, sep, value = (x.strip() for x in line.partition("="))
                if not sep:
                    continue  # the name line, or a comment
                low = key.lower()
                if low == "indegrees":
                    if value.lower() not in ("yes", "no"):
                        raise TrajectoryError(
                            f"inDegrees: expected yes or no, got '{value[:40]}'",
                            source,
                            f"line {k}",
                        )
                    in_degrees = value.lower() == "yes"
                elif low in ("nrows", "datarows"):
                    n_rows = _header_value(key, value, source, k)
                elif low in ("ncolumns", "datacolumns"):
                    n_cols = _header_value(key, value, source, k)
            offset = f.tell()
    except OSError as exc:
        raise TrajectoryError(f"cannot read: {exc.strerror or exc}", source) from None
    if n_cols is not None and n_cols != len(header):
        raise TrajectoryError(
            f"nColumns={n_cols} in the header, but {len(header)} column names", source, f"line {k}"
        )
    return Layout(header, in_degrees, n_rows, offset, k + 1)


def header_block(name: str, rows: int, columns: int, in_degrees: bool) -> bytes:
    """The lines before the column names of an OpenSim table, ``endheader`` included."""
    return (
        f"{name}\nversion=1\nnRows={rows}\nnColumns={columns}\n"
        f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n"
    ).encode()


__all__ = ["Layout", "force_suffix", "header_block", "opensim_names", "read_layout"]
