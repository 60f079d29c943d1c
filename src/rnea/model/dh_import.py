"""``rnea import-dh`` and ``rnea check`` on a robot given by a DH table (see
:mod:`rnea.model.dh`): the table read from its file, the description it converts to as YAML,
and the lines that show the conversion."""

from __future__ import annotations

import numpy as np

from ..errors import RobotError, visible
from .dh import CONVENTIONS, table_kind

#: The header of a description written by ``rnea import-dh`` (after its first lines).
IMPORT_NOTE = (
    "Each {i} is DH frame i moved to link i's centre of mass (the same axes): M_i is its "
    "pose in {0} at q = 0, A_i joint i's screw in {i}, mass and inertia (about the centre "
    "of mass, in {i}'s axes) the row's; the tip {n+1} is the last DH frame (with dh_tool "
    "after it). The motor terms Jm, B, Tc of a row are armature G^2 Jm, viscous G^2 B and "
    "coulomb |G| Tc."
)


def read_table(spec, source: str | None = None) -> tuple[dict, str] | None:
    """(the parsed description, ``"dh"`` or ``"mdh"``) of the robot YAML at ``spec`` (a
    path or a built-in name) when it is given by a table; None for any other robot."""
    from .builtin import resolve
    from .files import read_text, robot_format
    from .model import load_yaml_data

    source = source or str(spec)
    path = resolve(spec)
    text = read_text(path, source)
    if robot_format(path, text) != "yaml":
        return None
    d = load_yaml_data(text, source)
    key = table_kind(d)
    return None if key is None else (d, key)


def _inertia_form(link: dict) -> dict:
    """A link of :meth:`Model.to_dict` with its G as mass and inertia where G is exactly a
    body's at its centre of mass (always so for a table's links)."""
    G = np.asarray(link["G"])
    m = G[3, 3]
    if np.any(G[:3, 3:]) or np.any(G[3:, :3]) or np.any(G[3:, 3:] != m * np.eye(3)):
        return link
    out = {}
    for k, v in link.items():
        if k == "G":
            out["mass"], out["inertia"] = float(m), G[:3, :3].tolist()
        else:
            out[k] = v
    return out


def imported_description(
    spec,
    source: str | None = None,
    *,
    name: str | None = None,
    command: str | None = None,
    modified: bool | None = None,
    degrees: bool = False,
) -> tuple[dict, tuple]:
    """The rnea description (``links`` of M, A, mass and inertia; no table) of the robot
    YAML at ``spec`` whose links are a ``dh:`` or ``mdh:`` table, or of the CSV table at
    ``spec`` (``*.csv``, see :func:`table_from_csv`; ``modified`` and ``degrees`` are for
    it): the robot it loads as, written out (see :func:`description_text`), and that
    robot's warnings (naming the table's rows). ``name`` renames the robot; ``command`` is
    recorded in ``source``."""
    source = source or str(spec)
    from .model import from_dict

    if str(spec).lower().endswith(".csv"):
        from .files import read_text

        d, numbers = table_from_csv(read_text(spec, source, "table"), source, modified, degrees)
        key = table_kind(d) or ("mdh" if modified else "dh")
        try:
            model = from_dict(d, source)
        except RobotError as exc:
            where = _csv_place(exc.where, key, numbers)
            raise type(exc)(exc.message, exc.source, where) from None
        warnings = tuple(_csv_warning(w, key, numbers) for w in model.warnings)
    else:
        if modified is not None or degrees:
            flag = "--degrees" if degrees else "--modified"
            raise RobotError(
                f"{flag} is for a CSV table; a YAML table says it with its key (dh: or mdh:) "
                "and its angles with expressions (pi/2, radians(90))",
                source,
            )
        found = read_table(spec, source)
        if found is None:
            raise RobotError(
                "no dh or mdh table: expected a robot YAML with dh: (standard DH) or mdh: "
                "(modified DH) rows, or a CSV table (FILE.csv)",
                source,
            )
        d, key = found
        model = from_dict(d, source)
        warnings = model.warnings
    described = model.to_dict()
    described["links"] = [_inertia_form(link) for link in described["links"]]
    record = {"file": source, "format": CONVENTIONS[key]}
    if command:
        record["command"] = command
    out = {"name": described["name"] if name is None else name}
    if described.get("description"):
        out["description"] = described["description"]
    out["source"] = record
    out.update((k, v) for k, v in described.items() if k not in ("name", "description"))
    return out, warnings


#: The CSV columns of a row's keys that are lists: key -> its columns.
CSV_LISTS = {
    "com": ("com_x", "com_y", "com_z"),
    "inertia": ("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz"),
    "Tc": ("Tc_pos", "Tc_neg"),
    "qlim": ("qlim_lower", "qlim_upper"),
}
#: The CSV columns of a row's keys that are numbers or names.
CSV_SCALARS = ("name", "joint", "type", "a", "alpha", "d", "theta", "mass", "Jm", "G", "B", "Tc")


def table_from_csv(
    text: str, source: str, modified: bool | None, degrees: bool
) -> tuple[dict, list[int]]:
    """The description of a DH table in CSV, and the line number of each row: a header
    line, then one line per joint from the base out; columns (in any order; an empty cell
    is the key's default) ``a, alpha, d, theta, type, mass``, ``com_x..com_z``, ``Ixx, Iyy,
    Izz`` and optionally ``Ixy, Iyz, Ixz`` (about the centre of mass, in the DH frame's
    axes), ``Jm, G, B``, ``Tc`` or ``Tc_pos, Tc_neg``, ``qlim_lower, qlim_upper``, ``name``,
    ``joint``: the keys of a ``dh:`` row (see :mod:`rnea.model.dh`). A cell may be an
    expression (``pi/2``). ``modified``: the rows are modified DH (``mdh:``); ``degrees``:
    ``alpha``, ``theta`` and a revolute joint's ``qlim_*`` are in degrees."""
    import csv
    from pathlib import Path

    lines = list(csv.reader(text.splitlines()))
    header = [cell.strip() for cell in lines[0]] if lines else []
    if not any(header):
        raise RobotError("expected a header line of columns (a, alpha, d, theta, ...)", source)
    known = CSV_SCALARS + tuple(c for cols in CSV_LISTS.values() for c in cols)
    for j, column in enumerate(header):
        where = f"line 1, column {j + 1}"
        if column not in known:
            raise RobotError(
                f"unknown column '{column}' (columns: {', '.join(known)})", source, where
            )
        if header.index(column) != j:
            raise RobotError(f"column '{column}' twice", source, where)
    if "Tc" in header and ("Tc_pos" in header or "Tc_neg" in header):
        raise RobotError("give Tc (the same both ways) or Tc_pos and Tc_neg", source, "line 1")
    for pair in (CSV_LISTS["Tc"], CSV_LISTS["qlim"]):
        if (pair[0] in header) != (pair[1] in header):
            raise RobotError(f"give both {pair[0]} and {pair[1]}, or neither", source, "line 1")
    rows, numbers = [], []
    for number, cells in enumerate(lines[1:], start=2):
        if not any(cell.strip() for cell in cells):
            continue  # a blank line
        if len(cells) != len(header):
            raise RobotError(
                f"{len(cells)} cells for {len(header)} columns", source, f"line {number}"
            )
        row: dict = {c: v.strip() for c, v in zip(header, cells) if v.strip()}
        if degrees:
            revolute = row.get("type", "R") in ("R", "revolute")
            for c in ("alpha", "theta", *(CSV_LISTS["qlim"] if revolute else ())):
                if c in row:
                    row[c] = f"radians({row[c]})"
        for key, columns in CSV_LISTS.items():
            if key == "inertia" and not any(c in row for c in columns[3:]):
                columns = columns[:3]  # principal moments
            if any(c in row for c in columns):
                row[key] = [row.pop(c, "0") for c in columns]
            for c in CSV_LISTS[key]:
                row.pop(c, None)
        rows.append(row)
        numbers.append(number)
    if not rows:
        raise RobotError("no rows after the header: expected one line per joint", source)
    return {"name": Path(source).stem, "mdh" if modified else "dh": rows}, numbers


def _csv_place(where: str | None, key: str, numbers: list[int]) -> str | None:
    """A row's place (``dh[2].com[1]``) as the CSV's (``line 4, column com_y``)."""
    import re

    m = re.fullmatch(rf"{key}\[(\d+)\](?:\.(\w+)(?:\[(\d+)\])?)?", where or "")
    if m is None or int(m.group(1)) >= len(numbers):
        return where
    line = f"line {numbers[int(m.group(1))]}"
    field, index = m.group(2), m.group(3)
    if field is None:
        return line
    if field in CSV_LISTS and index is not None and int(index) < len(CSV_LISTS[field]):
        field = CSV_LISTS[field][int(index)]
    elif field in CSV_LISTS or field == "position_limit":
        columns = CSV_LISTS["qlim" if field == "position_limit" else field]
        return f"{line}, columns {', '.join(columns)}"
    return f"{line}, column {field}"


def _csv_warning(w, key: str, numbers: list[int]):
    """A warning naming a row (``dh[2].inertia: ...``) as naming the CSV's line."""
    if type(w) is not str:
        return w
    head, sep, rest = w.partition(": ")
    return f"{_csv_place(head, key, numbers)}{sep}{rest}" if sep else w


def description_text(d: dict) -> str:
    """An :func:`imported_description` as YAML, with a header on where it came from."""
    import textwrap

    from .yaml_writer import comment_text, to_yaml

    src = d["source"]
    header = [
        f"Converted from the {src['format']} table of {comment_text(src['file'])} by "
        "rnea import-dh."
    ]
    if src.get("command"):
        header.append(f"Command: {comment_text(src['command'])}")
    header.extend(textwrap.wrap(IMPORT_NOTE, 88))
    body = to_yaml(d).split("\n")
    while body and body[0].startswith("#"):  # the writer's own header (an import's)
        body.pop(0)
    return "\n".join([f"# {h}" for h in header] + body)


def conversion_lines(model, key: str, rows: int) -> list[str]:
    """What ``rnea check`` shows of a table's conversion: per joint its screw A_i in {i}
    and where {i} (at the link's centre of mass) is in {0} at q = 0, then the tip."""

    def vector(v) -> str:
        return "[" + ", ".join(f"{x:.6g}" for x in np.asarray(v) + 0.0) + "]"

    joints = [visible(j) for j in model.joint_names]
    width = max(len(j) for j in joints)
    lines = [
        f"converted from a {CONVENTIONS[key]} table ({key}: {rows} rows): each {{i}} is DH "
        "frame i moved to link i's centre of mass; at q = 0 (rnea import-dh writes it all):"
    ]
    screws = [vector(A) for A in model.A]
    swidth = max(len(a) for a in screws)
    for i, j in enumerate(joints):
        lines.append(
            f"  {j:<{width}}  A {screws[i]:<{swidth}}  {{i}} at {vector(model.M[i][:3, 3])}"
        )
    lines.append(f"  tip {{n+1}} at {vector(model.M_tip[:3, 3])}")
    return lines
