"""Contacts in the torques job (``rnea torques --floating LOG --contact NAME=LINK``): per
row, the contact wrenches that explain the base residual (:func:`rnea.contact_wrenches`),
written after the base residual, then the joint torques with them, the remaining residual
and whether the row was explained.

Output columns: ``base_mx..base_fz`` (the residual the contacts must supply, as without
contacts), then per contact ``NAME_fx NAME_fy NAME_fz`` (and ``NAME_mx NAME_my NAME_mz``
for a free or surface contact), the wrench ON the robot in {0}'s axes, the moment about
the contact point; then ``tau1..n`` with those wrenches; then ``residual_mx..residual_fz``,
the base residual that remains (on {b} in {b}), and ``contact_ok`` (1 explained, 0 not).

Which contacts are active: columns ``NAME_active`` (0/1) when the table has them (for every
contact, or for none), else from the contact point's height above z = 0 and speed in {0}
(``contact_height``, ``contact_speed``; the job says so, with the share of rows in
contact per contact).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError
from ..kernel import contacts as kc
from ..model import Model

#: The columns after tau: the remaining base residual and the row's verdict.
RESIDUAL = tuple(f"residual_{c}" for c in ("mx", "my", "mz", "fx", "fy", "fz"))
OK = "contact_ok"
#: Contact names whose columns NAME_fx .. are other columns of the output.
RESERVED = {"base": "base residual (base_mx ..)", "residual": "remaining residual"}
_NUMBER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_.-]*)\s*=\s*(.+)$")


@dataclass
class ContactSetup:
    """The torques job's contacts: ``contacts`` (:class:`rnea.Contact`), ``weights`` (k,)
    or None, ``height`` (m) and ``speed`` (m/s) of the activity test; and, once a table is
    read, the counts of a run (rows, rows active per contact, rows not explained)."""

    contacts: tuple
    weights: tuple | None = None
    height: float = kc.HEIGHT
    speed: float = kc.SPEED
    rows: int = 0
    active_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    failed: int = 0
    sums: np.ndarray = field(default_factory=lambda: np.zeros(2))
    weight: float = 0.0
    from_columns: bool = False
    first_failed: str | None = field(default=None)

    def wrench_columns(self) -> list[str]:
        return [c for ct in self.contacts for c in ct.columns()]

    def after_columns(self) -> list[str]:
        return [*RESIDUAL, OK]

    def active_columns(self) -> list[str]:
        return [f"{c.name}_active" for c in self.contacts]


def _pairs(specs, what: str, param: str) -> dict:
    """``NAME=VALUE`` strings (or a mapping) as {NAME: VALUE string}."""
    if isinstance(specs, dict):
        return {str(k): str(v) for k, v in specs.items()}
    out = {}
    for s in specs or ():
        m = _NUMBER.match(str(s))
        if not m:
            raise RneaError(f"`{param}`: expected NAME={what}, got '{s}'", params=(param,))
        out[m.group(1)] = m.group(2).strip()
    return out


def _number(text, param: str, name: str) -> float:
    try:
        x = float(text)
    except (TypeError, ValueError):
        x = float("nan")
    if not np.isfinite(x):
        raise RneaError(f"`{param}` {name}: expected a number, got '{text}'", params=(param,))
    return x


def setup(
    contacts, *, point=(), mu=None, sole=(), weights=(), contact_height=None, contact_speed=None
) -> ContactSetup | None:
    """A :class:`ContactSetup` from the options (None without contacts): ``contacts``
    ``NAME=LINK[:x,y,z]`` strings or :class:`rnea.Contact` objects; ``point`` names of
    contacts that are points (force only, in the friction cone; a comma list or a list);
    ``mu`` a number for every point and surface contact and/or ``NAME=MU`` strings;
    ``sole`` ``NAME=x0,x1,y0,y1`` strings (the contact NAME becomes a surface);
    ``weights`` ``NAME=W`` strings; ``contact_height`` (m), ``contact_speed`` (m/s) the
    activity test's bounds. A name of none of the contacts is a
    one-line error."""
    if isinstance(contacts, ContactSetup):
        return contacts
    if not contacts:
        given = [p for p, v in (("point", point), ("mu", mu), ("sole", sole),
                                ("weights", weights)) if v]  # fmt: skip
        if given:
            raise RneaError(
                f"`{given[0]}` is for contacts: give `contacts` NAME=LINK[:x,y,z]",
                params=(given[0], "contacts"),
            )
        return None
    base = kc.as_contacts(contacts)
    names = [c.name for c in base]
    for name in names:
        if name in RESERVED:
            raise RneaError(
                f"`contacts` {name}: its columns {name}_fx .. would be those of the "
                f"{RESERVED[name]}: name the contact otherwise",
                params=("contacts",),
            )

    def known(name, param):
        if name not in names:
            raise RneaError(
                f"`{param}` {name}: no contact of that name (the contacts: {', '.join(names)})",
                params=(param, "contacts"),
            )
        return name

    if isinstance(point, str):
        point = [point]
    point_names = {known(p.strip(), "point") for s in point or () for p in str(s).split(",")}
    mu_all, mus = None, {}
    for s in [mu] if isinstance(mu, (int, float, str)) else mu or ():
        if isinstance(s, (int, float)) or "=" not in str(s):
            mu_all = _number(s, "mu", "")
        else:
            mus.update(
                {known(k, "mu"): _number(v, "mu", k) for k, v in _pairs([s], "MU", "mu").items()}
            )
    sole_of = {}
    for k, v in _pairs(sole, "x0,x1,y0,y1", "sole").items():
        parts = v.split(",")
        if len(parts) != 4:
            raise RneaError(
                f"`sole` {k}: expected x0,x1,y0,y1 (m, in the contact frame's x, y axes), got "
                f"'{v}'",
                params=("sole",),
            )
        sole_of[known(k, "sole")] = tuple(_number(x, "sole", k) for x in parts)
    out = []
    for c in base:
        if c.name in point_names and c.name in sole_of:
            raise RneaError(
                f"contact {c.name}: a point contact has no sole (`point` or `sole`, not both)",
                params=("point", "sole"),
            )
        kind = "surface" if c.name in sole_of else "point" if c.name in point_names else c.kind
        m = mus.get(c.name, mu_all if mu_all is not None else c.mu)
        if c.name in mus and kind == "free":
            raise RneaError(
                f"`mu` {c.name}: a free contact has no friction cone (make it a point with "
                "`point` or a surface with `sole`)",
                params=("mu", "point", "sole"),
            )
        out.append(kc.Contact(c.name, c.frame, c.point, kind, m, sole_of.get(c.name, c.sole)))
    w = None
    if weights:
        pairs = _pairs(weights, "W", "weights").items()
        weight_of = {known(k, "weights"): _number(v, "weights", k) for k, v in pairs}
        w = tuple(weight_of.get(n, 1.0) for n in names)
        if not all(x > 0 for x in w):
            raise RneaError("`weights`: a contact's weight is > 0", params=("weights",))
    h = kc.HEIGHT if contact_height is None else _number(contact_height, "contact_height", "")
    v = kc.SPEED if contact_speed is None else _number(contact_speed, "contact_speed", "")
    if v < 0:
        raise RneaError("`contact_speed` is >= 0 (m/s)", params=("contact_speed",))
    return ContactSetup(tuple(out), w, h, v)


def prepare(plan: ContactSetup, model: Model, table, *, dump_dir=None, mimic_torques=False):
    """Check the contacts against the model and the table (one-line errors) and add the
    table's ``NAME_active`` columns to what it reads."""
    kc.refuse_fixed(model)
    from ..kernel.kinematics import resolve_frames

    for c in plan.contacts:
        try:
            resolve_frames(model, [c.frame])
        except RneaError as exc:
            raise RneaError(
                f"`contacts` {c.name}={c.frame}: {exc.message}", params=("contacts",)
            ) from None
    if dump_dir is not None or mimic_torques:
        what = "dump_dir" if dump_dir is not None else "mimic_torques"
        raise RneaError(f"`{what}` is not for a run with `contacts` yet", params=(what, "contacts"))
    header = set(table.reader.header)
    cols = plan.active_columns()
    present = [c for c in cols if c in header]
    if present and len(present) < len(cols):
        missing = [c for c in cols if c not in header]
        raise TrajectoryError(
            f"contact activity columns incomplete: {', '.join(present)} but not "
            f"{', '.join(missing)} (give NAME_active for every contact, or none to decide "
            "from the contact points' height and speed)",
            table.source,
            "header",
        )
    taken = {c for names in table.names.values() for c in names}
    for c in cols if present else ():
        if c in taken:
            raise TrajectoryError(
                f"column {c} is read as something else too (check `columns`)",
                table.source,
                "header",
                params=("columns",),
            )
    plan.from_columns = bool(present)
    if present:
        table.names["contacts_active"] = cols
    plan.active_rows = np.zeros(len(plan.contacts), dtype=np.int64)
    plan.weight = float(model.total_mass() * np.linalg.norm(model.gravity))


def rows(plan: ContactSetup, model: Model, table, rows, ftip, fext, base, threads) -> np.ndarray:
    """The output block (N, columns) of one chunk: base residual (6), the contacts' columns,
    tau, the remaining residual (6) and contact_ok."""
    q, qd, qdd = rows["q"], rows["qd"], rows["qdd"]
    N = q.shape[0]
    active = None
    if plan.from_columns:
        a = rows["contacts_active"]
        bad = ~np.isin(a, (0.0, 1.0))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise TrajectoryError(
                f"{plan.active_columns()[c]} is {a[r, c]!r}: activity is 0 or 1",
                table.source,
                f"row {rows.file_row(int(r)) + 1}",
            )
        active = a.astype(bool)
    res = kc.contact_wrenches(
        model, q, qd, qdd, base=base, contacts=plan.contacts, ftip=ftip, fext=fext,
        active=active, weights=plan.weights, height=plan.height, speed=plan.speed,
        threads=threads,
    )  # fmt: skip
    parts = [res.required]
    for c, ct in enumerate(plan.contacts):
        parts.append(res.wrenches[:, c, 3:])
        if ct.kind != "point":
            parts.append(res.wrenches[:, c, :3])
    parts += [res.tau, res.residual, res.ok[:, None].astype(np.float64)]
    plan.rows += N
    plan.sums += [(res.residual[:, 3:] ** 2).sum(), (res.residual[:, :3] ** 2).sum()]
    plan.active_rows += res.active.sum(axis=0)
    failed = np.flatnonzero(~res.ok)
    if failed.size and plan.failed == 0:
        plan.first_failed = f"row {rows.file_row(int(failed[0])) + 1}"
    plan.failed += int(failed.size)
    # Column-major (rows x columns, each column contiguous): the writer takes the columns
    # as they lie, and joins those of several chunks by plain copies.
    block = np.empty((sum(p.shape[1] for p in parts), N))
    o = 0
    for p in parts:
        block[o : o + p.shape[1]] = p.T
        o += p.shape[1]
    return block.T


def notes(plan: ContactSetup) -> list:
    """What the run says on stderr: how activity was decided and each contact's share of
    rows in contact (a note), and the rows not explained (a warning), if any."""
    from .differentiate import Note

    rows = max(plan.rows, 1)
    shares = ", ".join(
        f"{c.name} {100 * a / rows:.3g}%" for c, a in zip(plan.contacts, plan.active_rows)
    )
    if plan.from_columns:
        how = "contacts active from the NAME_active columns"
    else:
        how = (
            f"contacts active where the contact point is at most {plan.height:g} m above "
            f"z = 0 and at most {plan.speed:g} m/s fast in {{0}} (`contact_height`, "
            "`contact_speed`)"
        )
    f, m = np.sqrt(plan.sums / rows)
    w = plan.weight
    left = (
        f"RMS force {100 * f / w:.3g}% of the weight, RMS moment {100 * m / w:.3g}% of weight·m"
        if w > 0
        else f"RMS force {f:.3g} N, RMS moment {m:.3g} N m"
    )
    out: list = [
        Note(
            f"{how}: rows in contact: {shares}; the residual the contacts leave: {left}",
            ("contact_height", "contact_speed"),
        )
    ]
    if plan.failed:
        from ..errors import Worded

        out.append(
            Worded(
                f"{plan.failed} of {plan.rows} rows not explained by the contacts "
                f"(contact_ok 0; first {plan.first_failed}): no contact active, or the "
                "wrenches that would explain them break a friction cone or a sole, or the "
                "active contacts cannot supply the base residual (residual_* columns)"
            )
        )
    return out


__all__ = ["OK", "RESIDUAL", "ContactSetup", "notes", "prepare", "rows", "setup"]
