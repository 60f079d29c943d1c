"""OpenSim ExternalLoads files (``external_loads``): measured loads, such as ground reaction
forces, and the ``.mot`` table of their values.

An ExternalLoads file is OpenSim's XML description of the loads of its Inverse Dynamics
tool::

    <OpenSimDocument Version="40000">
      <ExternalLoads name="grf">
        <objects>
          <ExternalForce name="right">
            <applied_to_body>calcn_r</applied_to_body>
            <force_expressed_in_body>ground</force_expressed_in_body>
            <point_expressed_in_body>ground</point_expressed_in_body>
            <force_identifier>ground_force_v</force_identifier>
            <point_identifier>ground_force_p</point_identifier>
            <torque_identifier>ground_torque_</torque_identifier>
          </ExternalForce>
          ...
        </objects>
        <datafile>walk_grf.mot</datafile>
      </ExternalLoads>
    </OpenSimDocument>

``datafile`` (relative to the XML file's directory) is an OpenSim table (``time`` and the
loads' columns). Each ExternalForce reads, as OpenSim's ``ExternalForce`` does, the three
columns whose names begin with each identifier (in the file's order; exactly three): the
force (N) and the free torque (N m), both in the axes of ``force_expressed_in_body``, and
the point the force acts at (m), in ``point_expressed_in_body``'s frame (default: the origin
of ``applied_to_body``'s frame). An empty identifier or ``Unassigned`` is none (a force
without a point, a torque without a force); an ExternalForce with ``appliesForce`` false
(``isDisabled`` true in OpenSim 3) is left out.

Bodies are the robot's links (its base's name for a floating one) or named frames
(``model.frames``); ``ground`` is the world frame {0}. A body's frame is the rnea link frame
{i} (the centre of mass for a YAML robot's links, a URDF link's own frame where it is a
named frame). Each force becomes, per trajectory row, the load (m, f) on the link
``applied_to_body`` is (or is fixed to), in {0} about {0}'s origin (m = p x f + torque), as
``loads`` columns do (:mod:`rnea.io.loads`); the bodies' poses are those of the row's q
(and base pose).

Time: the table's rows are taken at the trajectory's times (seconds): a row at a time of the
table as it is, any other time linearly interpolated between the two samples around it
(OpenSim fits a spline through them instead: identical where the samples are dense). Rows
outside the table's time span are an error.
"""

from __future__ import annotations

import difflib
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError

#: The world frame's name in an ExternalLoads file (OpenSim's Ground).
GROUND = "ground"
#: Largest XML file read, bytes.
MAX_XML_BYTES = 1 << 22
#: Longest header line of the data file.
MAX_LINE = 1 << 20
#: Largest data file read (it is read whole: ground reactions of hours at 1 kHz fit).
MAX_DATA_BYTES = 1 << 29
#: A trajectory time this close to the data file's first or last time (s) is inside it.
TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ExternalForce:
    """One ExternalForce: ``name``; ``body`` (applied_to_body), ``force_in``
    (force_expressed_in_body: the axes of the force and the torque), ``point_in``
    (point_expressed_in_body); ``force``, ``point``, ``torque``: the three column indices
    of each in the data table (None: not given)."""

    name: str
    body: str
    force_in: str
    point_in: str
    force: tuple | None
    point: tuple | None
    torque: tuple | None


@dataclass(frozen=True)
class ExternalLoads:
    """An ExternalLoads file read: ``source`` (its path), ``datafile`` (the data table's
    path), ``forces`` (:class:`ExternalForce`), ``time`` (M,) increasing, s, and ``data``
    (M, c) the table's other columns, ``columns`` their names."""

    source: str
    datafile: str
    forces: tuple
    time: np.ndarray
    data: np.ndarray
    columns: tuple

    def values(self, t) -> np.ndarray:
        """The table's columns at the times ``t`` (N,) s: (N, c), a sample where t is its
        time, else linear between the two samples around t. Every t must lie within the
        table's span (see :func:`check_times`)."""
        t = np.asarray(t, dtype=np.float64)
        T = self.time
        if T.size == 1:
            return np.repeat(self.data, t.size, axis=0)
        t = np.clip(t, T[0], T[-1])
        j = np.clip(np.searchsorted(T, t, side="right") - 1, 0, T.size - 2)
        w = ((t - T[j]) / (T[j + 1] - T[j]))[:, None]
        # (1 - w) a + w b: a exactly at w = 0, b exactly at w = 1.
        return (1.0 - w) * self.data[j] + w * self.data[j + 1]

    def on_samples(self, t) -> np.ndarray:
        """(N,) bool: True where the time t is one of the table's (taken as it is)."""
        t = np.asarray(t, dtype=np.float64)
        j = np.clip(np.searchsorted(self.time, t), 0, self.time.size - 1)
        return self.time[j] == t


@dataclass
class Alignment:
    """What the rows of a run took from the data table: ``rows`` in all, ``exact`` of them
    at one of its times (the others interpolated)."""

    loads: ExternalLoads
    rows: int = 0
    exact: int = 0
    bodies: dict = field(default_factory=dict)

    def note(self) -> str:
        """One line saying what was done (rnea prints it as a note)."""
        ld = self.loads
        M = ld.time.size
        span = f"{ld.time[0]:.6g} to {ld.time[-1]:.6g} s"
        names = ", ".join(f.name for f in ld.forces)
        inter = self.rows - self.exact
        how = (
            "every row at one of its times"
            if inter == 0
            else f"{inter} of {self.rows} rows interpolated linearly between its samples"
        )
        return (
            f"external loads {names} from {os.path.basename(ld.datafile)} ({M} rows, {span}) "
            f"at the trajectory's times: {how}"
        )


def _text(element, tag) -> str | None:
    child = element.find(tag)
    if child is None or child.text is None:
        return None
    return child.text.strip()


def _given(identifier) -> bool:
    return bool(identifier) and identifier != "Unassigned"


def _is_true(text) -> bool:
    return (text or "").strip().lower() in ("true", "1", "yes")


def read(path) -> ExternalLoads:
    """The ExternalLoads file at ``path`` and its data table, as :class:`ExternalLoads`;
    every problem a one-line :class:`RneaError` naming the file (the XML, or the data table
    for its rows and columns)."""
    source = str(path)
    try:
        size = os.path.getsize(path)
        if size > MAX_XML_BYTES:
            raise RneaError(f"larger than {MAX_XML_BYTES} bytes: not an ExternalLoads file", source)
        with open(path, "rb") as f:
            text = f.read()
    except OSError as exc:
        raise RneaError(f"cannot read: {exc.strerror or exc}", source) from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RneaError(f"not XML ({exc})", source) from None
    top = root if root.tag == "ExternalLoads" else root.find("ExternalLoads")
    if top is None:
        raise RneaError(
            f"no <ExternalLoads> element (the root is <{root.tag}>): not an OpenSim "
            "ExternalLoads file",
            source,
        )
    datafile = _text(top, "datafile")
    if datafile is None or not _given(datafile):
        raise RneaError(
            "no <datafile>: the table of the loads' values (a .mot file) is needed", source
        )
    data_path = os.path.join(os.path.dirname(os.path.abspath(source)), datafile)
    if not os.path.isfile(data_path):
        raise RneaError(
            f"<datafile> {datafile}: no such file (looked for {data_path}; a relative path is "
            "relative to the ExternalLoads file)",
            source,
            "datafile",
        )
    header, time, data = read_table(data_path, datafile)
    found = top.findall("./objects/ExternalForce") or top.findall(".//ExternalForce")
    forces = []
    for k, element in enumerate(found):
        if _is_true(_text(element, "isDisabled")) or (
            _text(element, "appliesForce") is not None
            and not _is_true(_text(element, "appliesForce"))
        ):
            continue
        forces.append(_force(element, k, header, source, datafile))
    if not forces:
        raise RneaError("no ExternalForce (enabled) in <objects>: no load to apply", source)
    names = [f.name for f in forces]
    twice = sorted({x for x in names if names.count(x) > 1})
    if twice:
        raise RneaError(f"the ExternalForce name '{twice[0]}' is given twice", source)
    return ExternalLoads(source, data_path, tuple(forces), time, data, tuple(header))


def _force(element, k, header, source, datafile) -> ExternalForce:
    name = element.get("name") or f"force{k + 1}"
    where = f"ExternalForce {name}"
    body = _text(element, "applied_to_body")
    if body is None or not _given(body):
        raise RneaError("no <applied_to_body>: the body the load acts on", source, where)
    force_in = _text(element, "force_expressed_in_body") or GROUND
    point_in = _text(element, "point_expressed_in_body") or GROUND
    ids = {key: _text(element, f"{key}_identifier") for key in ("force", "point", "torque")}
    if not _given(ids["force"]) and not _given(ids["torque"]):
        raise RneaError(
            "neither <force_identifier> nor <torque_identifier>: it applies nothing", source, where
        )
    if _given(ids["point"]) and not _given(ids["force"]):
        raise RneaError(
            "<point_identifier> without <force_identifier>: a point for no force", source, where
        )
    cols: dict[str, tuple | None] = {}
    for key, identifier in ids.items():
        if not _given(identifier):
            cols[key] = None
            continue
        match = tuple(i for i, c in enumerate(header) if c.startswith(identifier))
        if len(match) != 3:
            got = ", ".join(header[i] for i in match) if match else "none"
            raise TrajectoryError(
                f"ExternalForce {name}'s {key}_identifier '{identifier}' (in "
                f"{os.path.basename(source)}) needs exactly 3 columns whose names begin with "
                f"it, its x, y, z; found {got}",
                datafile,
                "header",
            )
        cols[key] = match
    return ExternalForce(
        name, body, force_in, point_in, cols["force"], cols["point"], cols["torque"]
    )


def read_table(path, source) -> tuple[list, np.ndarray, np.ndarray]:
    """(column names after time, time (M,), data (M, c)) of the OpenSim table at ``path``;
    a row that is not numbers, a non-finite value, or times not increasing are one-line
    errors naming the line of ``source``."""
    from .opensim import read_layout

    layout = read_layout(path, source, MAX_LINE)
    if os.path.getsize(path) > MAX_DATA_BYTES:
        raise TrajectoryError(
            f"larger than {MAX_DATA_BYTES >> 20} MiB: an external loads table is read whole "
            "(cut it to the trajectory's time span)",
            source,
        )
    names = layout.header
    if not names or names[0].lower() != "time":
        raise TrajectoryError(
            f"the first column is '{names[0] if names else ''}', not time", source, "header"
        )
    with open(path, "rb") as f:
        f.seek(layout.offset)
        lines = f.read().decode("utf-8", errors="replace").splitlines()
    rows = []
    line = layout.line
    for k, text in enumerate(lines):
        if not text.strip():
            continue
        parts = text.split()
        if len(parts) != len(names):
            raise TrajectoryError(
                f"{len(parts)} values, expected {len(names)} (the columns)",
                source,
                f"line {line + k}",
            )
        try:
            values = [float(x) for x in parts]
        except ValueError:
            bad = next(x for x in parts if not _is_float(x))
            raise TrajectoryError(
                f"'{bad[:40]}' is not a number", source, f"line {line + k}"
            ) from None
        if not all(np.isfinite(values)):
            raise TrajectoryError(
                "a value is not finite (NaN or inf): the loads must be numbers",
                source,
                f"line {line + k}",
            )
        rows.append((line + k, values))
    if not rows:
        raise TrajectoryError("no data rows", source)
    if layout.rows is not None and layout.rows != len(rows):
        raise TrajectoryError(
            f"nRows={layout.rows} in the header, but {len(rows)} data rows", source
        )
    table = np.array([v for _, v in rows], dtype=np.float64)
    time = table[:, 0]
    steps = np.diff(time)
    if np.any(steps <= 0):
        r = int(np.argmax(steps <= 0)) + 1
        raise TrajectoryError(
            f"time {time[r]:.9g} does not follow {time[r - 1]:.9g}: the times must increase",
            source,
            f"line {rows[r][0]}",
        )
    return list(names[1:]), time, np.ascontiguousarray(table[:, 1:])


def _is_float(x) -> bool:
    try:
        float(x)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Body:
    """A body of an ExternalLoads file on a model: ``row`` its row of
    :func:`rnea.io.loads.link_poses` (-1: the world, ``ground``), ``M`` (4, 4) a named
    frame's pose in that link's frame (None: the link itself); ``fext`` its row of the
    kernel's loads (-1: none, the world or a fixed base)."""

    row: int
    M: np.ndarray | None
    fext: int


def resolve(loads: ExternalLoads, model) -> dict:
    """{body name: :class:`Body`} for every body ``loads`` names, on ``model``; an unknown
    name (with the closest one), or a load applied to the world or to a fixed base, is a
    one-line error naming the ExternalLoads file."""
    names = ([model.base_name] if model.floating else []) + list(model.link_names)
    index = {name: i for i, name in enumerate(names)}
    frames = {f.name: f for f in getattr(model, "frames", ())}
    out = {}
    for ef in loads.forces:
        where = f"ExternalForce {ef.name}"
        for key, name in (
            ("applied_to_body", ef.body),
            ("force_expressed_in_body", ef.force_in),
            ("point_expressed_in_body", ef.point_in),
        ):
            if key == "point_expressed_in_body" and ef.point is None:
                continue
            if name.lower() == GROUND and name not in index and name not in frames:
                body = Body(-1, None, -1)
            elif name in index:
                body = Body(index[name], None, index[name])
            elif name in frames:
                frame = frames[name]
                row = frame.parent + 1 if model.floating else frame.parent
                body = Body(row, np.asarray(frame.M, dtype=np.float64), row)
            else:
                close = difflib.get_close_matches(name, names + list(frames) + [GROUND], n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise RneaError(
                    f"{key} '{name}': {model.name} has no body (link or frame) '{name}'"
                    f"{hint}; its links: {', '.join(names[:8])}"
                    f"{', ...' if len(names) > 8 else ''}, and ground",
                    loads.source,
                    where,
                )
            if key == "applied_to_body" and body.fext < 0:
                what = "the ground" if body.row < 0 else f"{model.name}'s fixed base"
                raise RneaError(
                    f"applied_to_body '{name}' is {what}: a load there moves no joint",
                    loads.source,
                    where,
                )
            out[name] = body
    return out


def _pose(body: Body, R, p):
    """(R (N, 3, 3), p (N, 3)) of ``body``'s frame in {0}."""
    N = R.shape[0]
    if body.row < 0:  # the world, or a frame fixed to a fixed base: a constant pose
        M = np.eye(4) if body.M is None else body.M
        return np.broadcast_to(M[:3, :3], (N, 3, 3)), np.broadcast_to(M[:3, 3], (N, 3))
    Rb, pb = R[:, body.row], p[:, body.row]
    if body.M is None:
        return Rb, pb
    return Rb @ body.M[:3, :3], pb + Rb @ body.M[:3, 3]


def fext(model, loads: ExternalLoads, bodies: dict, t, q, pose=None) -> np.ndarray:
    """The kernel's loads (N, n, 6) (a floating base: (N, n + 1, 6), row 0 the base's) of
    ``loads`` at the times ``t`` (N,) s, the bodies placed by the kernel joints' ``q`` (N, n)
    and the base's ``pose`` (N, 7): each force f = R_F f_F, torque R_F m_F (F its
    force_expressed_in_body), point p = p_P + R_P p_P' (P its point_expressed_in_body; default
    the applied body's origin), as (p x f + torque, f) on the applied body's link."""
    from .loads import link_poses

    q = np.asarray(q, dtype=np.float64)
    N = q.shape[0]
    out = np.zeros((N, model.n + 1 if model.floating else model.n, 6))
    if N == 0:
        return out
    values = loads.values(t)
    R, p = link_poses(model, q, pose)
    for ef in loads.forces:
        applied = bodies[ef.body]
        RF = _pose(bodies[ef.force_in], R, p)[0]
        m = np.zeros((N, 3))
        if ef.force is not None:
            f = np.einsum("nij,nj->ni", RF, values[:, list(ef.force)])
            if ef.point is not None:
                RP, pP = _pose(bodies[ef.point_in], R, p)
                at = pP + np.einsum("nij,nj->ni", RP, values[:, list(ef.point)])
            else:
                at = _pose(applied, R, p)[1]
            m = m + np.cross(at, f)
            out[:, applied.fext, 3:] += f
        if ef.torque is not None:
            m = m + np.einsum("nij,nj->ni", RF, values[:, list(ef.torque)])
        out[:, applied.fext, :3] += m
    return out


def check_times(loads: ExternalLoads, t, source=None, where=None) -> None:
    """A one-line error when a time of ``t`` (N,) s lies outside the data table's span
    (``where``: a callable giving the place of row r in ``source``, for the message)."""
    t = np.asarray(t, dtype=np.float64)
    lo, hi = loads.time[0] - TIME_TOLERANCE, loads.time[-1] + TIME_TOLERANCE
    outside = (t < lo) | (t > hi) | ~np.isfinite(t)
    if not outside.any():
        return
    r = int(np.argmax(outside))
    raise TrajectoryError(
        f"time {t[r]:.9g} s is outside the external loads' times, {loads.time[0]:.9g} to "
        f"{loads.time[-1]:.9g} s ({os.path.basename(loads.datafile)}, of "
        f"{os.path.basename(loads.source)}): give a trajectory within them (or `start`, `end`)",
        source,
        where(r) if where is not None else None,
        params=("start", "end"),
    )


__all__ = [
    "GROUND",
    "Alignment",
    "Body",
    "ExternalForce",
    "ExternalLoads",
    "check_times",
    "fext",
    "read",
    "read_table",
    "resolve",
]
