"""Plots of rnea tables: one subplot per column, against time (or the row index).

Works on any table rnea reads or writes: trajectories (q1, qd1, ...), torques (tau1, ...),
the dump tables (V1_wx, Vdot2_vz, F3_fy, T1_px, ...), joint_torques.csv (tau_rb1, ...).
Column names of the form ``<quantity><link or joint>[_<component>]`` are laid out as a grid,
one row per link/joint and one column per quantity/component, labelled with their units;
other columns follow, one subplot each, but for the contact wrenches of ``rnea torques
--contact`` (``NAME_fx NAME_fy NAME_fz``, and ``NAME_mx..mz``; see
:func:`rnea.jobs.stats.contact_columns`): a subplot of each contact's force, its three
components together (N, in {0}), and one of its moment (N m).

matplotlib is an optional extra (``pip install 'rnea[plot]'``), imported on first use and
drawn with the Agg backend (no display needed).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError
from ..io.outputs import check_distinct_paths
from ..io.reader import TableReader, display_name

#: Above this many subplots a figure is no longer legible; ask for a selection instead.
MAX_AXES = 48
FORMATS = ("png", "pdf", "svg")
_NAME = re.compile(r"^(?P<qty>[A-Za-z_]*?[A-Za-z])(?P<idx>[0-9]+)(?:_(?P<comp>[A-Za-z0-9]+))?$")
_JOINT = {
    "q": ("rad", "m"),
    "qd": ("rad/s", "m/s"),
    "qdd": ("rad/s^2", "m/s^2"),
    "tau": ("N m", "N"),
}
_TWIST = {"V": ("rad/s", "m/s"), "Vdot": ("rad/s^2", "m/s^2"), "F": ("N m", "N")}


def require_matplotlib():
    try:
        import matplotlib  # noqa: F401  (only whether it is there)
    except ImportError:
        raise RneaError(
            "rnea plot needs matplotlib, which is not installed: pip install 'rnea[plot]'"
        ) from None


@dataclass(frozen=True)
class Column:
    """A table column as plotted: name, quantity, link/joint index (or None), component."""

    name: str
    qty: str
    idx: int | None
    comp: str | None

    @classmethod
    def parse(cls, name: str) -> Column:
        m = _NAME.match(name)
        if not m:
            return cls(name, name, None, None)
        return cls(name, m.group("qty"), int(m.group("idx")), m.group("comp"))

    @property
    def key(self) -> str:
        return f"{self.qty}_{self.comp}" if self.comp else self.qty

    def unit(self, kinds=None) -> str:
        """The SI unit of the column (joint kinds, when known, settle rad vs m)."""
        q, c = self.qty, self.comp
        joint_qty = "tau" if q.startswith("tau") else q
        if joint_qty in _JOINT and c is None:
            rot, lin = _JOINT[joint_qty]
            if kinds is not None and self.idx is not None and 1 <= self.idx <= len(kinds):
                return lin if kinds[self.idx - 1] == "prismatic" else rot
            return f"{rot} or {lin}"
        if q in _TWIST and c:
            return _TWIST[q][0] if c[0] in "wm" else _TWIST[q][1]
        if q == "T" and c:
            return "m" if c.startswith("p") else "1"
        if q == "ftip" or self.name.startswith("ftip_"):
            comp = self.name.rsplit("_", 1)[-1]
            return "N m" if comp.startswith("m") else "N"
        if q in ("t", "time"):
            return "s"
        return ""


def _int_list(text, what: str) -> set:
    if text is None:
        return None
    out = set()
    for part in filter(None, (p.strip() for p in re.split(r"[,\s]+", str(text)))):
        if not part.isdigit():
            raise RneaError(f"`{what}`: expected numbers such as 1,3, got '{text}'", params=(what,))
        out.add(int(part))
    return out


def _name_list(text):
    if text is None:
        return None
    if isinstance(text, (list, tuple, set)):
        text = ",".join(text)
    return [p for p in (s.strip() for s in str(text).split(",")) if p]


def select_columns(header, time_name=None, *, links=None, quantities=None, select=None):
    """The columns to plot, in header order, as :class:`Column` objects.

    ``select``: exact names; ``links``: link/joint numbers ("1,3"); ``quantities``: names
    of quantities (tau, q, V, F), components (wz, fy) or both (V_wz). Filters combine.
    """
    names = [h for h in header if h != time_name]
    chosen = _name_list(select)
    if chosen is not None:
        absent = [c for c in chosen if c not in header]
        if absent:
            raise RneaError(
                f"`select`: no column {', '.join(absent)} (the table has "
                f"{', '.join(header[:12])}{', ...' if len(header) > 12 else ''})",
                params=("select",),
            )
        names = [h for h in names if h in chosen]
    cols = [Column.parse(h) for h in names]
    idx = _int_list(links, "links")
    if idx is not None:
        cols = [c for c in cols if c.idx in idx]
    qty = _name_list(quantities)
    if qty is not None:
        qs = set(qty)
        cols = [c for c in cols if c.qty in qs or c.comp in qs or c.key in qs or c.name in qs]
    if not cols:
        raise RneaError(
            "no column left to plot after `links`/`quantities`/`select` "
            f"(the table has {', '.join(header[:12])}"
            f"{', ...' if len(header) > 12 else ''})",
            params=("links", "quantities", "select"),
        )
    return cols


def _layout(cols):
    """(nrows, ncols, {name: (row, col)}): links/joints as rows, quantities as columns."""
    indexed = [c for c in cols if c.idx is not None]
    other = [c for c in cols if c.idx is None]
    rows = sorted({c.idx for c in indexed})
    keys = list(dict.fromkeys(c.key for c in indexed))
    ncols = max(1, len(keys))
    if not indexed:
        ncols = 1 if len(other) <= 8 else math.ceil(len(other) / 8)
    place = {c.name: (rows.index(c.idx), keys.index(c.key)) for c in indexed}
    r0 = len(rows)
    for j, c in enumerate(other):
        place[c.name] = (r0 + j // ncols, j % ncols)
    nrows = r0 + math.ceil(len(other) / ncols)
    return nrows, ncols, place


def read_columns(source, wanted, reader: TableReader | None = None) -> dict:
    """Whole float64 columns of a table (CSV or Parquet; - for stdin), or of an open
    ``reader`` (stdin or a pipe can be opened only once)."""
    with contextlib.nullcontext(reader) if reader is not None else TableReader(source) as r:
        blocks = [c.columns for c in r.chunks(list(wanted))]
    return {w: np.concatenate([b[w] for b in blocks]) if blocks else np.empty(0) for w in wanted}


def plot_table(
    source,
    dest=None,
    *,
    links=None,
    quantities=None,
    select=None,
    title=None,
    kinds=None,
    dpi: int = 100,
    x: str | None = None,
    columns=None,
):
    """Draw the table ``source`` and return the matplotlib Figure (saved to ``dest`` if given).

    ``kinds``: the robot's joint kinds ("revolute"/"prismatic"/...), to label q and tau in
    rad or m and N m or N; without them both are named. ``x``: the column to plot against
    (default: the time column, t or time, or the one ``columns`` (a
    :class:`rnea.io.columns.ColumnMap`, ``-c t=NAME``) names; without one the row number).
    Raises :class:`RneaError` when nothing or too much (more than :data:`MAX_AXES`
    subplots) is selected, or when ``x`` or the mapped time column is not in the table.
    """
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..io.columns import ColumnMap

    if dest is not None:
        _check_dest(dest)
        check_distinct_paths([source], [dest])
    with TableReader(source) as reader:
        header = reader.header
        source_name = reader.source
        time_name = _x_column(header, x, columns or ColumnMap(), source_name)
        cols = select_columns(header, time_name, links=links, quantities=quantities, select=select)
        cols, groups = _contact_groups(header, cols)
        if len(cols) > MAX_AXES:
            raise RneaError(
                f"{len(cols)} columns selected: more than {MAX_AXES} subplots are "
                "not legible; choose some with `links` 1,2 and/or `quantities` "
                "wz,fy",
                params=("links", "quantities"),
            )
        wanted = [m.name for c in cols for m in groups.get(c.name, [c])]
        data = read_columns(source, ([time_name] if time_name else []) + wanted, reader)
    rows = len(data[wanted[0]])
    xs = data[time_name] if time_name else np.arange(1, rows + 1)
    if not time_name:
        xlabel = "row"
    elif x is None or x == (columns or ColumnMap()).time_column(header):
        xlabel = f"{time_name} [s]"  # a time column: seconds, as rnea writes it
    else:
        unit = Column.parse(time_name).unit(kinds)
        xlabel = f"{time_name} [{unit}]" if unit else time_name

    nrows, ncols, place = _layout(cols)
    size = (min(max(6.4, 3.2 * ncols + 0.6), 30), min(1.9 * nrows + 0.9, 40))  # inches
    fig = Figure(figsize=size, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(nrows, ncols)
    first = None
    bottom = {}
    for c in cols:
        r, k = place[c.name]
        ax = fig.add_subplot(grid[r, k], sharex=first)
        first = first or ax
        if c.name in groups:  # a contact's force or moment: its components together
            for j, m in enumerate(groups[c.name]):
                ax.plot(xs, data[m.name], lw=1.0, color=f"C{j}", label=m.name[-2:])
            ax.legend(fontsize=7, loc="upper right")
            unit = "N" if c.name.endswith("_f") else "N m"
        else:
            ax.plot(xs, data[c.name], lw=1.0, color=f"C{(c.idx or 1) - 1}")
            unit = c.unit(kinds)
        ax.set_title(f"{c.name} [{unit}]" if unit else c.name, fontsize=9, loc="left")
        ax.tick_params(labelsize=8)
        ax.grid(True, alpha=0.3)
        ax.margins(x=0)
        if k not in bottom or r > bottom[k][0]:
            bottom[k] = (r, ax)
    for _r, ax in bottom.values():
        ax.set_xlabel(xlabel, fontsize=8)
    for ax in fig.axes:
        if not any(ax is b for _, b in bottom.values()):
            ax.tick_params(labelbottom=False)
    fig.suptitle(title or f"{source_name}  ({rows} rows)", fontsize=10)
    if dest is not None:
        save(fig, dest)
    return fig


def _contact_groups(header, cols):
    """(``cols`` with each contact's selected force (moment) components replaced by one
    column NAME_f (NAME_m) where the first of them was, {that name: the components})."""
    from ..jobs.stats import contact_columns

    contacts = contact_columns(header)
    groups: dict = {}
    out = []
    for c in cols:
        name, _, comp = c.name.rpartition("_")
        # An indexed name (F2_fx of a dump table, foot1_fx) keeps its grid layout.
        if (
            c.idx is None
            and name in contacts
            and len(comp) == 2
            and comp[0] in "fm"
            and comp[1] in "xyz"
        ):
            key = f"{name}_{comp[0]}"
            if key not in groups:
                groups[key] = []
                out.append(Column(key, key, None, None))
            groups[key].append(c)
            continue
        out.append(c)
    return out, groups


def _x_column(header, x, columns, source) -> str | None:
    """The column plotted along the x axis: ``x``, else the table's time column (as
    ``columns`` names it), else None (the row number)."""
    if x is not None:
        if x not in header:
            raise RneaError(
                f"`x`: no column '{x}' (the table has {', '.join(header[:12])}"
                f"{', ...' if len(header) > 12 else ''})",
                source,
                params=("x",),
            )
        return x
    if columns.time is not None and columns.time not in header:
        raise RneaError(
            f"time column '{columns.time}' (-c t={columns.time}) not in the "
            f"header: {', '.join(header[:12])}"
            f"{', ...' if len(header) > 12 else ''}",
            source,
        )
    return columns.time_column(header)


def _check_dest(dest):
    dest = str(dest)
    ext = dest.rsplit(".", 1)[-1].lower() if "." in os.path.basename(dest) else ""
    if ext not in FORMATS:
        raise RneaError(f"the output file must end in {', '.join('.' + f for f in FORMATS)}", dest)
    directory = os.path.dirname(os.path.abspath(dest))
    if not os.path.isdir(directory):
        raise RneaError(f"output directory does not exist: {directory}", dest)
    if os.path.isdir(dest):
        raise RneaError("is a directory, expected an output file name", dest)


def save(fig, dest):
    """Write the figure atomically (a temporary file beside ``dest``, renamed on success).

    The figure is rendered in memory first: the PNG and PDF writers seek in their file,
    which a FIFO at ``dest`` (written in place) cannot do."""
    import io

    from ..io.outputs import atomic_path

    _check_dest(dest)
    ext = str(dest).rsplit(".", 1)[-1].lower()
    buf = io.BytesIO()
    fig.savefig(buf, format=ext)
    with atomic_path(dest, suffix=f".{ext}") as tmp, open(tmp, "wb") as f:
        f.write(buf.getvalue())


__all__ = ["Column", "display_name", "plot_table", "save", "select_columns"]
