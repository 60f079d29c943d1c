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
    spec, source: str | None = None, *, name: str | None = None, command: str | None = None
) -> tuple[dict, tuple]:
    """The rnea description (``links`` of M, A, mass and inertia; no table) of the robot
    YAML at ``spec`` whose links are a ``dh:`` or ``mdh:`` table: the robot it loads as,
    written out (see :func:`description_text`), and that robot's warnings (naming the
    table's rows). ``name`` renames the robot; ``command`` is recorded in ``source``."""
    source = source or str(spec)
    found = read_table(spec, source)
    if found is None:
        raise RobotError(
            "no dh or mdh table: expected a robot YAML with dh: (standard DH) or mdh: "
            "(modified DH) rows",
            source,
        )
    d, key = found
    from .model import from_dict

    model = from_dict(d, source)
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
    return out, model.warnings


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
