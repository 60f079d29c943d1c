"""The table commands for tables in memory: pandas, polars or pyarrow in, the same kind out.

    import rnea
    model = rnea.load_robot("ur5")
    out = rnea.torques(model, df)                       # t, tau1..tau6, df's index kept
    out = rnea.torques(model, df, columns={"q": "{joint}_pos", "t": "stamp"}, derive=True)
    M = rnea.mass_matrix_table(model, df)               # also gravity_table, bias_table,
    qdd = rnea.forward_table(model, df)                 # tip_forces_table, simulate_table

One function per table command, named after it (``rnea torques`` -> :func:`torques`,
``rnea mass-matrix`` -> :func:`mass_matrix_table`, ...; the ``_table`` suffix keeps them
apart from the array functions :func:`rnea.mass_matrix`, :func:`rnea.gravity_torques`, ...
of the same quantities). Each takes the command's options as keywords, with the same
names (``columns``, ``ftip``, ``loads``, ``degrees``, ``time_unit``, ``start``, ``end``,
``every``, ``names``, ``allow_nonfinite``, ``ignore_extra``, ``threads``), and returns the
command's output columns in its order (the time column first when the input has one).

The input is read by the very job the command runs (:mod:`rnea.jobs.commands`,
:mod:`rnea.jobs.torques`), from an in-memory pyarrow Table; its output is held in memory
(:class:`rnea.io.writer.MemoryOutput`: nothing is written to the file system) and comes back
as the input's kind, so that a table run and the command's output are the same numbers, bit for
bit. pandas and polars are optional: a table of either is recognised by its type without
importing them; any object with the Arrow PyCapsule interface (``__arrow_c_stream__``), a
pyarrow Table or RecordBatch, or a dict of columns is taken too (a pyarrow Table out).
A pandas input keeps its index (the rows kept by ``start``/``end``/``every``); pandas NaN
is NaN (an error unless ``allow_nonfinite``).
"""

from __future__ import annotations

import contextlib
import importlib
import weakref

import numpy as np

from ..errors import RneaError
from ..io.columns import BASE_OUTPUT, BASE_WRENCH, ColumnMap, output_columns
from ..io.reader import PARQUET_BATCH_ROWS, ArrowSource, float_column
from ..io.writer import MemoryOutput
from ..kernel import core, dynamics
from ..kernel import terms as derived
from ..model import Model
from .commands import (
    check_increasing_time,
    check_simulation_seconds,
    joint_header,
    named_joint_vector,
)
from .table import (
    TIME_UNITS,
    InputTable,
    Rows,
    TableOptions,
    base_groups,
    check_ftip,
    output_header,
)

#: What messages call a table in memory.
NAME = "<table>"


def _kind(table) -> str:
    """ "pandas", "polars", "arrow" (a pyarrow Table or batch, a dict, a PyCapsule
    exporter)."""
    module = type(table).__module__.split(".")[0]
    if module == "pandas" and hasattr(table, "columns") and hasattr(table, "index"):
        return "pandas"
    if module == "polars" and hasattr(table, "to_arrow"):
        return "polars"
    return "arrow"


def to_arrow(table):
    """(a pyarrow Table of ``table``, its kind, the pandas index or None)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    kind = _kind(table)
    if type(table).__module__.split(".")[0] == "pandas" and kind != "pandas":
        raise RneaError(
            f"expected a table, got a pandas {type(table).__name__} (one column): "
            "give a DataFrame (series.to_frame(), or pd.DataFrame({...}))"
        )
    if kind == "pandas":
        frame = table.rename(columns=str)
        _refuse_complex({c: d for c, d in frame.dtypes.items()})
        # A float64 column without NaN as an Arrow array over the DataFrame's own memory
        # (no copy, no null scan); the others as pyarrow converts them.
        direct = {}
        plain = frame.columns.nlevels == 1 and frame.columns.is_unique
        for k, dtype in enumerate(frame.dtypes if plain else ()):
            if dtype == np.float64 and isinstance(dtype, np.dtype):
                a = frame.iloc[:, k].to_numpy()
                if a.ndim == 1 and a.flags.c_contiguous and not np.isnan(a).any():
                    direct[k] = pa.array(a)
        rest = [k for k in range(frame.shape[1]) if k not in direct]
        try:
            arrow = pa.Table.from_pandas(frame.iloc[:, rest], preserve_index=False)
        except (pa.ArrowException, ValueError, TypeError) as exc:
            raise RneaError(
                f"{NAME}: cannot read the DataFrame's columns ({str(exc).splitlines()[0][:200]})"
            ) from None
        # pandas' NaN arrives as a null: NaN it is (not finite, unless allowed).
        converted = iter(
            pc.fill_null(c, float("nan")) if pa.types.is_floating(c.type) and c.null_count else c
            for c in arrow.columns
        )
        cols = [direct[k] if k in direct else next(converted) for k in range(frame.shape[1])]
        names = [str(c) for c in frame.columns]
        return pa.Table.from_arrays(cols, names=names), kind, table.index
    if kind == "polars":
        return table.to_arrow(), kind, None
    if isinstance(table, pa.Table):
        return table, kind, None
    if isinstance(table, pa.RecordBatch):
        return pa.Table.from_batches([table]), kind, None
    if isinstance(table, dict):
        arrays = {str(k): np.asarray(v) for k, v in table.items()}
        _refuse_complex({k: a.dtype for k, a in arrays.items()})
        try:
            return pa.table(arrays), kind, None
        except (pa.ArrowException, ValueError, TypeError) as exc:
            raise RneaError(f"{NAME}: cannot make a table of the dict ({exc})") from None
    if hasattr(table, "__arrow_c_stream__"):
        try:
            return pa.table(table), kind, None
        except (pa.ArrowException, ValueError, TypeError) as exc:
            raise RneaError(
                f"{NAME}: cannot read the {type(table).__name__} as a table "
                f"({str(exc).splitlines()[0][:200]})"
            ) from None
    raise RneaError(
        f"expected a table (pandas, polars or pyarrow; or a dict of columns), got "
        f"{type(table).__name__}; for arrays use rnea.inverse_dynamics and the "
        "other array functions"
    )


def _refuse_complex(dtypes: dict):
    """Complex columns are an error (their imaginary part would be dropped)."""
    bad = [str(c) for c, d in dtypes.items() if getattr(d, "kind", "") == "c"]
    if bad:
        raise RneaError(
            f"{NAME}: column{'s' if len(bad) > 1 else ''} {', '.join(bad[:6])} "
            f"hold{'' if len(bad) > 1 else 's'} complex numbers: give the real "
            "numbers"
        )


def _back(arrow, kind: str, index):
    if kind == "pandas":
        frame = arrow.to_pandas()
        if index is not None:
            frame.index = index
        return frame
    if kind == "polars":
        import polars as pl

        return pl.from_arrow(arrow)
    return arrow


def column_map(columns) -> ColumnMap | None:
    """``columns`` as a :class:`ColumnMap`: a dict ({"q": "{joint}_pos", "t": "stamp"}),
    KEY=NAME strings (one, or a list, as :meth:`rnea.io.columns.ColumnMap.parse` reads),
    a ColumnMap, or None."""
    if columns is None or isinstance(columns, ColumnMap):
        return columns
    if isinstance(columns, str):
        columns = [columns]
    if isinstance(columns, dict):
        columns = [f"{k}={v}" for k, v in columns.items()]
    return ColumnMap.parse(list(columns))


def _kept_index(index, arrow, columns: ColumnMap | None, options: TableOptions):
    """The pandas index at the rows the job keeps (the job's own rule,
    :meth:`TableOptions.keep`)."""
    if index is None or not options.filters:
        return index
    name = (columns or ColumnMap()).time_column(arrow.column_names)
    t = None
    if name is not None:
        import pyarrow as pa

        t_in = float_column(arrow.column(name).cast(pa.float64()))
        scale = TIME_UNITS[options.time_unit]
        t = t_in if scale == 1.0 else t_in * scale
    keep, _ = options.keep(arrow.num_rows, t)
    return index[keep]


def _run(
    job,
    model: Model,
    table,
    *,
    columns=None,
    degrees=False,
    time_unit="s",
    start=None,
    end=None,
    every=1,
    names="index",
    direct: str | None = None,
    **kwargs,
):
    """``job(model, source, dest, ...)`` on ``table``; the result as the input's kind.
    ``direct``: the table function's key in :data:`_DIRECT`, when its arguments let
    :func:`_direct` run it (which it tries first)."""
    if not isinstance(model, Model):
        raise RneaError(
            f"expected a robot model (rnea.load_robot(...)) first, got {type(model).__name__}"
        )
    if direct is not None and not set(kwargs) - _ACCEPTS[direct]:
        given = _given_options(
            degrees, time_unit, start, end, every, names, columns, kwargs.get("threads"),
            bool(kwargs.get("allow_nonfinite")), bool(kwargs.get("ignore_extra")),
        )  # fmt: skip
        if given is not None:
            own = {k: kwargs[k] for k in _DIRECT_KEYWORDS if k in kwargs}
            out = _direct(direct, model, table, options=given, **own)
            if out is not None:
                return out
    import pyarrow as pa

    arrow, kind, index = to_arrow(table)
    cmap = column_map(columns)
    options = TableOptions(
        degrees=degrees, time_unit=time_unit, start=start, end=end, every=every, names=names
    )
    dest = MemoryOutput(NAME)  # the job's output, held in memory: no file is written
    job(model, ArrowSource(arrow, NAME), dest, columns=cmap, options=options, **kwargs)
    out = pa.table(dict(zip(dest.header, dest.columns(len(dest.header)))))
    return _back(out, kind, _kept_index(index, arrow, cmap, options))


#: The direct path's options by the arguments they were made from (the last few calls'),
#: and each one's repr (a key of :func:`_header_table`'s).
_GIVEN: dict = {}
_REPRS: dict = {}


def _given_options(degrees, time_unit, start, end, every, names, columns, threads,
                   allow_nonfinite, ignore_extra):  # fmt: skip
    """The :class:`TableOptions` of a direct call, or None where they are wrong (the job's
    checks then say what is wrong); the same arguments without a column map give the same
    object (the direct path does not change it)."""
    args = (degrees, time_unit, start, end, every, names, threads, allow_nonfinite, ignore_extra)
    key = tuple((x.__class__, x) for x in args)  # True is not 1, 2.0 not 2
    try:
        kept = _GIVEN.get(key) if columns is None else None
    except TypeError:  # an argument that is not hashable: not kept
        key, kept = None, None
    if kept is not None:
        return kept
    try:
        given = TableOptions(
            degrees=degrees, time_unit=time_unit, start=start, end=end, every=every,
            names=names, columns=column_map(columns), threads=threads,
            allow_nonfinite=allow_nonfinite, ignore_extra=ignore_extra,
        )  # fmt: skip
    except Exception:
        return None
    if columns is None and key is not None:
        if len(_GIVEN) >= 16:
            _GIVEN.clear()
            _REPRS.clear()
        _GIVEN[key] = given
        _REPRS[id(given)] = repr(given)
    return given


class _Header:
    """The column names of a table, all :class:`InputTable` reads before the rows."""

    def __init__(self, names):
        self.column_names = names


def _segments(table, kind):
    """(column names, rows, fetch) of a table whose columns can be read where they lie, or
    None: ``fetch(wanted)`` gives the row segments [(start, stop, {name: (rows,) float64
    view})] of the ``wanted`` columns, or None where one is not float64 without nulls
    (the job then reads the table, and converts or refuses what it holds). The fewest
    calls into the table's library: each costs tens of microseconds once the core's pass
    has pushed the library's code and objects out of the caches."""
    if kind == "pandas":
        frame = table
        if frame.columns.nlevels != 1 or not frame.columns.is_unique:
            return None
        mgr = getattr(frame, "_mgr", None)
        # One float64 block: a (rows, columns) view of it (no copy), else column by column
        # (a frame of several blocks would be copied whole by to_numpy). Two columns or
        # more in one block: a numpy block (an extension array is a block of its own).
        whole = frame.to_numpy() if getattr(mgr, "nblocks", 0) == 1 < frame.shape[1] else None
        if whole is not None and whole.dtype == np.float64:
            dtypes = None
        else:
            whole = None
            # The blocks' dtypes (frame.dtypes builds a Series of them, slower by far).
            dtypes = list(mgr.get_dtypes() if hasattr(mgr, "get_dtypes") else frame.dtypes)
            # Columns to_arrow converts without a message (no complex, object or extension).
            if not all(isinstance(d, np.dtype) and d.kind in "fiub" for d in dtypes):
                return None
        names = _index_names(frame.columns)
        N = frame.shape[0]
        at = {c: k for k, c in enumerate(names)}

        def fetch(wanted):
            cols = {}
            for c in wanted:
                k = at[c]
                if whole is not None:
                    cols[c] = whole[:, k]
                elif dtypes[k] == np.float64:
                    cols[c] = frame.iloc[:, k].to_numpy()
                else:
                    return None
            return [(0, N, cols)]

        return names, N, fetch
    if kind == "polars":
        names = table.columns

        def fetch(wanted):
            try:  # a view of each column's one chunk, or an error (chunks, nulls, bools)
                cols = {c: table.get_column(c).to_numpy(allow_copy=False) for c in wanted}
            except Exception:  # read as Arrow: chunks by the union of their cuts
                return _arrow_fetch(table.to_arrow(), names)(wanted)
            if any(x.dtype != np.float64 or x.ndim != 1 for x in cols.values()):
                return None  # other dtypes, arrays per row: the job says what they are
            return [(0, table.height, cols)]

        return names, table.height, fetch
    arrow = to_arrow(table)[0]
    names = [str(c) for c in arrow.column_names]
    return names, arrow.num_rows, _arrow_fetch(arrow, names)


#: The names of the pandas column Indexes seen last ({id: (weak reference, names)}).
_INDEX_NAMES: dict = {}


def _index_names(index) -> list:
    """[str(c) for c in index], kept for the next call on the same Index (an Index does
    not change; iterating one of pandas' string Index costs a microsecond a name)."""
    kept = _INDEX_NAMES.get(id(index))
    if kept is not None and kept[0]() is index:
        return kept[1]
    names = [str(c) for c in index]
    if len(_INDEX_NAMES) >= 64:
        _INDEX_NAMES.clear()
    with contextlib.suppress(TypeError):  # an Index without weak references: not kept
        _INDEX_NAMES[id(index)] = (weakref.ref(index), names)
    return names


def _arrow_fetch(arrow, names):
    """:func:`_segments`' fetch of a pyarrow Table with the column ``names``."""

    def fetch(wanted):
        import pyarrow as pa

        at = {c: k for k, c in enumerate(names)}
        cols = {c: arrow.column(at[c]) for c in wanted}
        f64 = pa.float64()
        if any(col.type != f64 or col.null_count for col in cols.values()):
            return None
        if all(col.num_chunks == 1 for col in cols.values()):
            views = {}
            for c, col in cols.items():
                chunk = col.chunk(0)
                views[c] = np.frombuffer(
                    chunk.buffers()[1], dtype=np.float64, count=len(chunk), offset=chunk.offset * 8
                )
            return [(0, arrow.num_rows, views)]
        out, start = [], 0  # chunks that differ between columns: batches of the union's cuts
        for batch in arrow.select(list(wanted)).to_batches():
            stop = start + batch.num_rows
            if batch.num_rows:
                out.append((start, stop, {c: float_column(batch.column(c)) for c in wanted}))
            start = stop
        return out

    return fetch


#: The table functions :func:`_direct` runs: (required groups, per-joint output prefix,
#: the rates the kernel reads from columns, gravity).
_DIRECT = {
    "torques": (("q", "qd", "qdd"), "tau", ("qd", "qdd"), True),
    "gravity": (("q",), "g", (), True),
    "bias": (("q", "qd"), "c", ("qd",), False),
    "tip_forces": (("q",), "tau", (), False),
    "mass_matrix": (("q",), None, (), True),
    "forward": (("q", "qd", "tau"), "qdd", ("qd", "tau"), True),
    "kinematics": (("q", "qd", "qdd"), None, ("qd", "qdd"), True),
}


#: Each model's tables resolved from a header (:func:`_header_table`), kept with it.
_HEADERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _header_table(model, names, required, optional, options, nonfinite=True):
    """The :class:`rnea.jobs.table.InputTable` of a table with the column ``names`` (its
    groups' columns resolved, every header check made: anything wrong raises), closed; the
    same resolution is kept for the next call with the same header and options (a model
    and its options do not change)."""
    key = (tuple(names), required, optional, _REPRS.get(id(options)) or repr(options), nonfinite)
    kept = _HEADERS.get(model)
    if kept is None:
        kept = _HEADERS[model] = {}
    it = kept.get(key)
    if it is None:
        it = InputTable(
            model,
            ArrowSource(_Header(list(names)), NAME),
            required,
            optional,
            columns=options.columns,
            allow_nonfinite=options.allow_nonfinite and nonfinite,
            ignore_extra=options.ignore_extra,
            options=options,
        )
        it.close()
        if len(kept) >= 32:  # a few tables' headers per model
            kept.clear()
        kept[key] = it
    return it


#: forward's output columns of a floating base's acceleration (the body twist's derivative).
_BASE_ACCELERATION = tuple(f"base_d{c}" for c in ("wx", "wy", "wz", "vx", "vy", "vz"))

#: The floating base's column groups each job reads (none: at rest at the identity).
_BASE_READS = {
    "torques": ("base_pose", "base_twist", "base_dtwist"),
    "gravity": ("base_pose",),
    "bias": ("base_twist",),
    "forward": ("base_pose", "base_twist"),
}

#: The keywords each job of :data:`_DIRECT` takes (a call with any other goes to the job,
#: which refuses it); those of :data:`_DIRECT_KEYWORDS` are handed to :func:`_direct`.
_COMMON = {"allow_nonfinite", "ignore_extra", "threads"}
_ACCEPTS = {
    "torques": _COMMON
    | {"ftip", "loads", "external_loads", "contacts", "derive", "base_velocity"}
    | {"mimic_torques", "progress"},
    "gravity": _COMMON,
    "bias": _COMMON,
    "mass_matrix": _COMMON,
    "tip_forces": _COMMON | {"ftip", "loads"},
    "forward": _COMMON | {"ftip", "loads"},
    "kinematics": _COMMON
    | {"frames", "reference", "jacobian", "com", "momentum", "base_velocity", "progress"},
    "simulate": {"q0", "qd0", "dt", "ftip", "loads", "base0", "twist0", "ignore_extra"}
    | {"check_unit", "unit_names"},
}
#: The keywords of a table function :func:`_direct` takes (the others only as options).
_DIRECT_KEYWORDS = (
    *("ftip", "frames", "reference", "jacobian", "com", "momentum"),
    *("q0", "qd0", "dt", "base0", "twist0", "check_unit"),
)


def _direct(command: str, model: Model, table, *, options, ftip=None, **kinematics):
    """The table function ``command`` (a key of :data:`_DIRECT`) on ``table`` with its
    columns read where they lie by the compiled core (no copies of the inputs, their checks
    in the same pass) and the output
    written straight into the columns of the table returned: the job's numbers, bit for
    bit. None (the job then runs, and says what it says) where that does not apply: a
    robot with mimic, ball or loop joints, a floating base (but for torques and M), a
    range, ``every`` or degrees, columns that are not float64 without nulls, and any table
    the job would refuse or warn about (a value that is not finite, angles that may be
    degrees, a base quaternion off 1, a row whose M is not positive definite)."""
    if command == "simulate":
        return _simulate_direct(model, table, options, ftip=ftip, **kinematics)
    if (
        not model.coordinates.trivial
        or model.loops is not None
        or options.filters
        or options.degrees
    ):
        return None
    kind = _kind(table)
    try:
        found = _segments(table, kind)
        if found is None:
            return None
        names, N, fetch = found
        f = check_ftip(ftip, options.allow_nonfinite)
        header = None
        if command == "kinematics":
            kinematics, header = _kinematics_header(model, options, **kinematics)
        plan = _plan(command, model, names, options, f is not None, header)
        threads = dynamics.worker_count(options.threads)
    except Exception:  # the job says what is wrong, in its words
        return None
    if N == 0 or plan is None:
        return None
    segments = fetch(plan.wanted)
    if segments is None:
        return None
    # An Arrow table's time column, immutable, is the output's too (no copy); a pandas
    # one is copied (the frames must not share memory), as are time columns in pieces.
    time_name = plan.time_name
    shared = time_name is not None and kind != "pandas" and len(segments) == 1
    head = 1 if time_name and not shared else 0
    block = np.empty((head + plan.width, N))  # the output's columns, t first
    if command == "kinematics":
        peak, bad = _kinematics_columns(
            model, plan.it, segments, block[head:], plan.extra, threads, **kinematics
        )
    elif command == "forward":
        peak, bad = _forward_columns(plan, segments, block[head:], f, threads)
    else:
        peak, bad = _kernel_columns(plan, segments, block[head:], f, threads)
    if any(bad.tolist()) or not plan.plain(segments, peak):
        return None
    if head:
        for start, stop, cols in segments:
            block[0, start:stop] = cols[time_name]
    time = segments[0][2][time_name] if shared else None
    return _from_block(block, plan, kind, table, time)


def _plan(command, model, names, options, tip_given: bool, header=None):
    """The :class:`_Plan` of ``command`` on a table with the column ``names`` (kept with
    the header's resolution), or None where the direct path does not apply; anything the
    job would refuse in the header raises."""
    required, _, _, _ = _DIRECT[command]
    bases = base_groups(model, _BASE_READS.get(command, ())) if model.floating else ()
    optional = () if command == "kinematics" else ("ftip",)
    if command == "forward" and model.floating:  # the wrench on the base, when given
        optional += (BASE_WRENCH,)
    it = _header_table(model, names, required + bases, optional, options)
    plans = it.__dict__.setdefault("direct_plans", {})
    key = (command, tip_given, None if header is None else tuple(header))
    if key not in plans:
        skip = command == "tip_forces" and not tip_given and "ftip" not in it.names
        plans[key] = None if skip else _Plan(command, model, it, options, tip_given, header)
    return plans[key]


#: A constant column's entry of a :class:`_Plan`'s inputs: (buffer, index), "k" the plan's
#: constants (0 first, then the floating base's pose at rest), "f" the call's tip wrench.
_ZERO = ("k", 0)


class _Columns:
    """An output's column names (``header``), and their pandas Index once made."""

    def __init__(self, header):
        self.header = header
        self.columns = None


class _Plan(_Columns):
    """What the direct path of one table function on one header does, found once: the
    columns it reads (``wanted``; those the core only scans, ``extra``), the core's input
    columns in their order (``spec``: a column's name, or a constant), the gravity, the
    thresholds of the degrees check and the output's columns. Made from the header's
    :class:`rnea.jobs.table.InputTable` and kept with it (a model does not change)."""

    def __init__(self, command, model, it, options, tip_given: bool, header=None):
        from ..kernel.dynamics import HOME_POSE
        from .table import DEGREES_ANGLE, DEGREES_LIMIT_FACTOR, DegreesCheck

        _, prefix, rates, gravity = _DIRECT[command]
        n, nv, floating = model.n, model.nv, model.floating
        self.command, self.model, self.it = command, model, it
        time = self.time_name = it.time_name
        self.wanted = list(
            dict.fromkeys(([time] if time else []) + [c for v in it.names.values() for c in v])
        )
        bases = base_groups(model, _BASE_READS.get(command, ()))
        reads_tip = command in ("torques", "tip_forces", "forward")
        if command == "forward":
            bases = (*bases, BASE_WRENCH)
        used = {
            c
            for g in ("q", *rates, *(("ftip",) if reads_tip else ()), *bases)
            for c in it.names.get(g, ())
        }
        self.extra = [c for c in self.wanted if c not in used]
        self.consts = np.array([0.0, *HOME_POSE])

        def group(grp, width=n):
            return list(it.names[grp]) if grp in it.names else [_ZERO] * width

        tip = [_ZERO] * 6  # gravity and bias read no tip wrench (its columns only checked)
        if reads_tip:
            tip = group("ftip", 6)
            if "ftip" not in it.names and tip_given:
                tip = [("f", e) for e in range(6)]
        if command == "mass_matrix":
            spec = group("q")
        elif command == "forward":
            spec = [c for g in ("q", "qd", "tau") for c in it.names[g]] + tip
            if floating:
                for b in (*base_groups(model, ("base_pose", "base_twist")), BASE_WRENCH):
                    spec += group(b, 6)
        elif command == "kinematics":
            spec = []
        else:
            spec = group("q")
            spec += group("qd") if command in ("torques", "bias") else [_ZERO] * n
            spec += group("qdd") if command == "torques" else [_ZERO] * n
            spec += tip
            if floating:
                home = [("k", 1 + e) for e in range(7)]
                rest = {"base_pose": home, "base_twist": [_ZERO] * 6, "base_dtwist": [_ZERO] * 6}
                for b in base_groups(model):
                    spec += list(it.names[b]) if b in it.names else rest[b]
        self.spec = spec + self.extra
        self.joint_terms = command == "torques" and model.has_joint_terms
        if command == "forward":
            self.vdot0, self.g = model.vdot0, None
            if floating:  # gravity as the base's acceleration, as forward_dynamics takes it
                self.vdot0, self.g = np.zeros(6), np.ascontiguousarray(-model.vdot0[3:])
            self.terms = model.joint_terms
        else:
            self.vdot0, self.g = (model.vdot0 if gravity else np.zeros(6)), None
            if floating:  # gravity as the base's acceleration, as inverse dynamics takes it
                self.vdot0, self.g = np.zeros(6), np.ascontiguousarray(-self.vdot0[3:])
        # The degrees check (rnea.jobs.table.DegreesCheck) where no chunk's figures could
        # warn: a column's peak over its threshold (q's angles; qd's where the robot has
        # velocity limits) and angles all whole numbers in the first 1000 rows leave the
        # decision to the job.
        K = len(self.spec) if command != "kinematics" else 3 * n + len(self.extra)
        limit = np.full(K, np.inf)
        self.whole = []
        if not it.degrees:
            looks = DegreesCheck(model, it.names)
            if looks.angular:
                angular = np.asarray(looks.angular, dtype=int)
                limit[angular] = np.minimum(DEGREES_ANGLE, DEGREES_LIMIT_FACTOR * looks.reach)
                if "qd" in rates and np.isfinite(looks.limits).any():
                    at = n + np.asarray(looks.angular_v, dtype=int)
                    limit[at] = DEGREES_LIMIT_FACTOR * looks.limits
                self.whole = [it.names["q"][j] for j in looks.angular]
        # (column, threshold) where one applies (a NaN limit: none, as NaN compares false).
        self.limits = [(k, float(x)) for k, x in enumerate(limit) if x < np.inf]
        # A floating base's quaternion columns, checked near the tolerance.
        self.quaternion = it.names["base_pose"][3:] if "base_pose" in bases else None
        if command == "kinematics":
            names = output_header(model, header, "-", None, time)
            self.width = len(header)
        elif command == "mass_matrix":
            from .commands import mass_matrix_header

            names = output_header(model, mass_matrix_header(n, floating), "-", options, time)
            self.width = nv * nv
        else:
            if command == "forward":  # the base's twist derivative, then qdd
                names = list(_BASE_ACCELERATION[: nv - n]) + output_columns(model, prefix, prefix)
            else:
                names = list(BASE_OUTPUT[: nv - n]) + output_columns(model, prefix)
            names = output_header(model, names, "-", options, time)
            self.width = nv
        super().__init__(names)

    def inputs(self, cols: dict, rows: int, f) -> list:
        """The core's input columns of a segment's ``cols`` ({name: (rows,) view}); a
        constant as a column of stride 0 over its one value."""
        bufs = {"k": self.consts, "f": f}
        return [
            cols[s]
            if s.__class__ is str
            else np.ndarray((rows,), np.float64, bufs[s[0]], 8 * s[1], (0,))
            for s in self.spec
        ]

    def plain(self, segments, peak) -> bool:
        """Whether the job would read the table without a word: its angles cannot look
        like degrees (decided here only where no chunk's figures could warn; the job
        decides the rest), and a floating base's quaternions are unit ones well within the
        tolerance. ``peak``: the largest |x| of each input column over the table."""
        p = peak.tolist()  # a few entries: Python's comparisons beat numpy's set-up
        if any(p[k] > x for k, x in self.limits):
            return False
        if self.whole:
            first = segments[0][2]
            # Whole numbers in the first 1000 rows: the job decides. A fraction in the
            # first row settles it.
            if all(first[c][0].is_integer() for c in self.whole):
                x = np.column_stack([first[c][:1000] for c in self.whole])
                if np.all(x == np.round(x)):
                    return False
        if self.quaternion is not None:
            for _, _, cols in segments:
                w, x, y, z = (cols[c] for c in self.quaternion)
                norm = np.sqrt(((w * w + x * x) + y * y) + z * z)
                # Near the tolerance or past it: the job's own sum decides (and says so).
                if (np.abs(norm - 1.0) > 0.5e-6).any():
                    return False
        return True


def _kernel_columns(plan, segments, out, f, threads):
    """The compiled core on each segment's columns, into ``out`` (the output's columns,
    (width, N)): inverse dynamics for torques, gravity, bias and tip-forces (zeros for the
    rates a command has none of), M for mass_matrix; (peak, bad) of the plan's input
    columns."""
    model, n = plan.model, plan.model.n
    K = len(plan.spec)
    peak, bad = np.zeros(K), np.zeros(K, dtype=np.int64)
    f = None if f is None else np.ascontiguousarray(f)
    for start, stop, cols in segments:
        rows = stop - start
        view = out[:, start:stop].T  # (rows, width), a view of the output's columns
        inputs = plan.inputs(cols, rows, f)
        if plan.command == "mass_matrix":
            core.model(model).mass_matrix_columns(
                rows, inputs, model.armature, view, peak, bad, threads
            )
            continue
        core.newton_euler_columns(model, rows, inputs, plan.vdot0, plan.g, view, peak, bad, threads)
        if plan.joint_terms:
            _joint_terms(model, inputs[n : 2 * n], inputs[2 * n : 3 * n], view.T[model.nv - n :])
    return peak, bad


def _joint_terms(model, qd, qdd, tau):
    """The motor side of each joint added to its torque column, tau[j] (rows,) += armature
    qdd_j + viscous qd_j + Coulomb + offset: column by column (qd, qdd lists of (rows,)
    columns), each entry the operations of :func:`rnea.inverse_dynamics` in its order (the
    same terms left out: those zero on every joint), so the same bits."""
    coulomb = bool(np.any(model.coulomb_pos) or np.any(model.coulomb_neg))
    offset, armature = bool(np.any(model.offset)), bool(model.armature.any())
    for j in range(model.n):
        f = model.viscous[j] * qd[j]
        if coulomb:
            x = qd[j]
            f = f + np.where(x >= 0.0, model.coulomb_pos[j], model.coulomb_neg[j]) * np.tanh(
                x / model.coulomb_velocity[j]
            )
        if offset:
            f = f + model.offset[j]
        if armature:
            f = model.armature[j] * qdd[j] + f
        tau[j] += f


def _forward_columns(plan, segments, out, f, threads):
    """Forward dynamics by the core's ABA on each segment's columns, into ``out`` (nv, N;
    a floating base's acceleration first, under the wrench on it where the table has one,
    else none); (peak, bad) of the plan's input columns (q, qd, tau, ftip, the base's and
    the extra ones), bad made nonzero where the ABA fails (M not positive definite: the
    job then says where)."""
    K = len(plan.spec)
    peak, bad = np.zeros(K), np.zeros(K, dtype=np.int64)
    ok = np.empty(out.shape[1], dtype=np.uint8)
    f = None if f is None else np.ascontiguousarray(f)
    for start, stop, cols in segments:
        rows = stop - start
        core.model(plan.model).forward_dynamics_columns(
            rows, plan.inputs(cols, rows, f), plan.vdot0, *plan.terms, out[:, start:stop].T,
            ok[start:stop], peak, bad, threads, g=plan.g,
        )  # fmt: skip
    if not ok.all():
        bad[:] = 1
    return peak, bad


#: Rows a gather runs on one thread below (a thread costs more than the copy of fewer).
GATHER_ROWS = 1 << 16


def _gather(columns, out, peak, bad, threads: int):
    """out (rows, k) = the k ``columns`` side by side, scanned into ``peak`` and ``bad``
    (:func:`rnea.kernel.core.gather_columns`)."""
    rows = out.shape[0]
    core.gather_columns(rows, columns, out, peak, bad, threads if rows >= GATHER_ROWS else 1)


def _kinematics_header(model, options, frames, reference="local", **what) -> tuple:
    """(the kinematics job's keywords, its output columns), checked as the job checks them
    (anything it would refuse raises)."""
    from ..kernel import kinematics as kin
    from .kinematics import checked_frames, kinematics_header

    if reference not in kin.REFERENCES:
        raise ValueError(reference)
    frames = checked_frames(model, frames)
    header = kinematics_header(model, frames, names=options.names, **what)
    if len(set(header)) != len(header):
        raise ValueError("a column twice")
    return dict(frames=frames, reference=reference, **what), header


def _kinematics_columns(model, it, segments, out, extra, threads, **kinematics):
    """The kinematics job's blocks on the rows the core gathers from the columns (and checks
    in that pass), into ``out`` (columns, N); (peak, bad) of q, qd, qdd and ``extra``."""
    from .kinematics import BLOCK_ENTRIES, kinematics_block

    n, N = model.n, out.shape[1]
    groups = {g: np.empty((N, n)) for g in ("q", "qd", "qdd")}
    K = 3 * n + len(extra)
    peak, bad = np.zeros(K), np.zeros(K, dtype=np.int64)
    rest = np.empty((N, len(extra)))
    for start, stop, cols in segments:
        for k, (g, rows) in enumerate(groups.items()):
            _gather(
                [cols[c] for c in it.names[g]], rows[start:stop],
                peak[k * n : (k + 1) * n], bad[k * n : (k + 1) * n], threads,
            )  # fmt: skip
        if extra:
            _gather(
                [cols[c] for c in extra], rest[start:stop], peak[3 * n :], bad[3 * n :], threads
            )
    if bad.any():
        return peak, bad
    frames, jacobian = kinematics["frames"], kinematics.get("jacobian", False)
    if not (jacobian or kinematics.get("com") or kinematics.get("momentum")):
        # Poses, twists and accelerations: one pass of the core for the three (the job's
        # three functions compute each as this one call does), into the output's columns.
        from ..kernel import kinematics as kin

        specs = kin.resolve_frames(model, frames)
        got = kin.compiled_outputs(
            model, groups["q"], groups["qd"], groups["qdd"], specs, kinematics["reference"],
            None, threads, "Q", "V", "A",
        )  # fmt: skip
        for a in range(len(frames)):
            for k, (name, w) in enumerate((("Q", 7), ("V", 6), ("A", 6))):
                at = 19 * a + (0, 7, 13)[k]
                out[at : at + w] = got[name][:, a].T
        return peak, bad
    # The job's blocks (their temporaries bounded as its are).
    step = max(1, BLOCK_ENTRIES // max(1, 36 * model.n * len(frames) if jacobian else 1))
    for a in range(0, N, step):
        b = min(N, a + step)
        block = kinematics_block(
            model, groups["q"][a:b], groups["qd"][a:b], groups["qdd"][a:b], None, frames,
            kinematics["reference"], jacobian, kinematics.get("com", False),
            kinematics.get("momentum", False), threads,
        )  # fmt: skip
        out[:, a:b] = block.T
    return peak, bad


def _simulate_direct(model, table, options, q0, qd0=None, dt=None, ftip=None, base0=None,
                     twist0=None, check_unit=True):  # fmt: skip
    """``rnea simulate`` on ``table`` by the job's own steps on the whole table at once
    (the torque and tip-wrench columns gathered and checked by the core in one pass), or
    None where the job is to run: a floating base, mimic or ball joints, loads, a range,
    ``every`` or degrees, and any table or argument it would refuse (it then says why)."""
    if (
        model.floating
        or not model.coordinates.trivial
        or model.loops is not None
        or options.filters
        or options.degrees
        or base0 is not None
        or twist0 is not None
    ):
        return None
    n = model.n
    try:
        found = _segments(table, _kind(table))
        if found is None:
            return None
        names, N, fetch = found
        dt = derived.check_dt(derived.DEFAULT_DT if dt is None else dt)
        q0 = named_joint_vector(model, "q0", q0)
        qd0 = np.zeros(n) if qd0 is None else named_joint_vector(model, "qd0", qd0)
        f = check_ftip(ftip, flag=False)
        it = _header_table(model, names, ("tau",), ("ftip",), options, nonfinite=False)
        threads = dynamics.worker_count(options.threads)
    except Exception:
        return None
    if N == 0 or it.time_name is None or it.degrees:
        return None
    groups = {"t": [it.time_name], **{g: it.names[g] for g in ("tau", "ftip") if g in it.names}}
    segments = fetch(list(dict.fromkeys(c for v in groups.values() for c in v)))
    if segments is None:
        return None
    rows = {g: np.empty((N, len(v))) for g, v in groups.items()}
    bad = np.zeros(1, dtype=np.int64)
    cuts = []  # the job's chunks: each segment in pieces of PARQUET_BATCH_ROWS rows
    for start, stop, cols in segments:
        cuts += range(start, stop, PARQUET_BATCH_ROWS)
        for g, v in groups.items():
            peak, seen = np.zeros(len(v)), np.zeros(len(v), dtype=np.int64)
            _gather([cols[c] for c in v], rows[g][start:stop], peak, seen, threads)
            bad += seen.sum()
    if bad.any():
        return None
    t_in = rows["t"][:, 0]
    scale = TIME_UNITS[options.time_unit]
    t = t_in if scale == 1.0 else t_in * scale  # seconds, as the job integrates them
    chunk = Rows(0, t)
    try:
        check_increasing_time(it, chunk, t, None)
        if check_unit and options.time_unit == "s":
            # The stamps the job judges: its first chunks, until there are enough.
            ends = [*cuts[1:], N]
            first = next((e for e in ends if e > 300), N)
            from .differentiate import UNIT_STEP

            # The job's rule refuses a median step of UNIT_STEP or more; the steps are all
            # positive here, so a span under half of them at UNIT_STEP each (a margin of 2
            # for rounding) has a median below it: nothing to judge.
            if t[first - 1] - t[0] >= 0.5 * UNIT_STEP * ((first - 1) // 2):
                check_simulation_seconds(it, t[:first], ("time_unit='{}'", "check_unit=False"))
        ft = (
            rows["ftip"] if "ftip" in rows else (np.zeros((1, 6)) if f is None else f.reshape(1, 6))
        )
        q, qd, qdd, status, _, _ = derived.simulate_block(
            model, t, rows["tau"], ft, q0, qd0, dt, model.vdot0, None, None
        )
    except Exception:
        return None
    if status:
        return None
    block = np.empty((1 + 3 * n, N))
    block[0] = t_in
    for k, x in enumerate((q, qd, qdd)):
        block[1 + k * n : 1 + (k + 1) * n] = x.T
    plans = it.__dict__.setdefault("direct_plans", {})
    if "simulate" not in plans:
        names = joint_header("q", n) + joint_header("qd", n) + joint_header("qdd", n)
        plans["simulate"] = _Columns(output_header(model, names, "-", options, it.time_name))
    return _from_block(block, plans["simulate"], _kind(table), table)


def _from_block(block, header, kind: str, table, time=None):
    """A (columns, rows) block as a table of ``kind`` with ``header`` (the column names, or
    the :class:`_Columns` that has them), each row of the block a column (no copy); ``time``
    (rows,) the first column when given (an Arrow table's own, shared); a pandas table
    keeps the input's index."""
    kept = header if isinstance(header, _Columns) else None
    names = kept.header if kept is not None else header
    if kind == "pandas":
        import pandas as pd

        if kept is None:
            columns = pd.Index(names)
        else:  # the header's Index made once (from a list, the slowest part of a frame)
            if kept.columns is None:
                kept.columns = pd.Index(names)
            columns = kept.columns.copy()  # the frame's own: its name may be set
        return pd.DataFrame(block.T, columns=columns, index=table.index, copy=False)
    if kind == "polars":
        import polars as pl

        series = [] if time is None else [pl.Series(names[0], time)]
        series += [pl.Series(c, x) for c, x in zip(names[len(series) :], block)]
        return pl.DataFrame(series)
    import pyarrow as pa

    return pa.Table.from_arrays(([] if time is None else [time]) + list(block), names=names)


def torques(
    model: Model,
    table,
    *,
    columns=None,
    ftip=None,
    loads=(),
    external_loads=None,
    contacts=None,
    derive=False,
    derive_method: str | None = None,
    derive_window=None,
    derive_order: int | None = None,
    base_velocity: str = "body",
    degrees: bool = False,
    time_unit: str = "s",
    start: float | None = None,
    end: float | None = None,
    every: int = 1,
    names: str = "index",
    allow_nonfinite: bool = False,
    ignore_extra: bool = False,
    threads: int | None = None,
    mimic_torques: bool = False,
):
    """``rnea torques`` on a table: q1..qn, qd1..qdn, qdd1..qddn (rad, rad/s, rad/s^2, or m
    for prismatic joints) in; t (when present), tau1..taun (N m or N) out; a floating base
    base_mx..base_fz first. ``derive``: take qdd (and qd) from t and q as ``derive``
    does: True or "auto" (measured qd columns used when the table has them all), "qdd"
    (they must be there) or "all" (both from q); ``derive_method`` (default "local", a
    window chosen from the noise), ``derive_window`` as "0.02s" or a sample count,
    ``derive_order`` (see :func:`rnea.jobs.differentiate.derive_log`).
    ``ftip`` (6,): a constant tip wrench in {n+1}; ``loads``: NAME=LINK strings. See the
    module docstring for the input kinds and the other keywords (the CLI's options).

    Args:
        model: The robot.
        table: A pandas, polars or pyarrow table (or any Arrow stream, or a dict of
            columns) with the command's column names.
        columns: Column names other than the command's, as a dict
            (``{"q": "{joint}_pos", "t": "stamp"}``) or ``KEY=NAME`` strings.
        ftip: A constant tip wrench (6,) in {n+1} (N m, N), for tables without ftip
            columns.
        loads: Loads as ``NAME=LINK`` strings (columns ``NAME_fx`` .. in {0}).
        external_loads: An OpenSim ExternalLoads file (path): its forces and their
            datafile (.mot) as loads too, at the table's times (it needs a time column;
            see :mod:`rnea.io.external_loads`).
        contacts: A floating base's contacts: ``NAME=LINK[:x,y,z]`` strings (free 6-D
            wrenches), :class:`rnea.Contact` objects, or a
            :class:`rnea.jobs.contacts.ContactSetup` (``setup(contacts, point=, mu=,
            sole=, weights=, contact_height=, contact_speed=)``, as the command line's
            options); the output then has each contact's
            wrench after base_mx..base_fz, tau with them, residual_mx..residual_fz and
            contact_ok (see :mod:`rnea.jobs.contacts`; ``NAME_active`` columns are read).
        derive: False, True or "auto", "qdd" or "all" (or a
            :class:`rnea.jobs.differentiate.Derivation`).
        derive_method: The derivation method (default "local").
        derive_window: The derivation window, "0.02s" or a sample count.
        derive_order: The derivation's polynomial order.
        base_velocity: A floating base's velocity columns: "body" (the body twist) or
            "mujoco" (a free joint's qvel and qacc).
        degrees: Angles in degrees (and deg/s, deg/s^2) instead of radians.
        time_unit: The unit of the time column: "s", "ms", "us" or "ns".
        start: The first time kept, s.
        end: The last time kept, s.
        every: Keep every k-th row.
        names: Output columns by index (``"index"``: tau1..) or by joint name
            (``"joints"``).
        allow_nonfinite: Let NaN and infinities through instead of refusing them.
        ignore_extra: Read a table with columns for joints past the robot's.
        threads: Threads for the compiled core.
        mimic_torques: Also each mimic joint's own torque, a column tau_{name} per mimic
            joint, after the others.

    Returns:
        The same kind of table as ``table``: t (when present), then tau1..taun (N m or N),
        a floating base's base_mx..base_fz first; a pandas index is kept. Mimic or ball
        joints: the independent joints' columns (a ball's NAME_mx..NAME_mz; see
        :func:`rnea.io.columns.joint_columns`).

    Raises:
        RneaError: A missing or malformed column, or bad values (the message names them).
    """
    job = _job("torques", "torques")
    derivation = None
    if derive:
        from .differentiate import Derivation

        derivation = (
            derive
            if isinstance(derive, Derivation)
            else Derivation(
                derive_method or "local",
                derive_window,
                *(() if derive_order is None else (derive_order,)),
                what="auto" if derive is True else derive,
                names="table",
            )
        )
    elif (derive_method, derive_window, derive_order) != (None, None, None):
        raise RneaError("derive_method, derive_window and derive_order need derive=True")
    plain = not (loads or external_loads is not None or contacts or mimic_torques)
    return _run(
        job,
        model,
        table,
        direct="torques" if plain and derivation is None and base_velocity == "body" else None,
        columns=columns,
        ftip=ftip,
        loads=loads,
        external_loads=external_loads,
        contacts=contacts,
        derive=derivation,
        base_velocity=base_velocity,
        degrees=degrees,
        time_unit=time_unit,
        start=start,
        end=end,
        every=every,
        names=names,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=ignore_extra,
        threads=threads,
        mimic_torques=mimic_torques,
        progress=False,
    )


def _job(module: str, name: str):
    """The job ``name`` of :mod:`rnea.jobs` ``module``, imported when it runs (the direct
    path runs none: an import statement costs tens of microseconds in a cold call)."""

    def run(*args, **kwargs):
        return getattr(importlib.import_module(f".{module}", __package__), name)(*args, **kwargs)

    return run


def _common(name: str, command: str, what: str, extra: str = ""):
    job = _job("commands", name)

    def run(
        model: Model,
        table,
        *,
        columns=None,
        degrees: bool = False,
        time_unit: str = "s",
        start: float | None = None,
        end: float | None = None,
        every: int = 1,
        names: str = "index",
        allow_nonfinite: bool = False,
        ignore_extra: bool = False,
        threads: int | None = None,
        **kwargs,
    ):
        return _run(
            job,
            model,
            table,
            direct=name if name in _DIRECT and not kwargs.get("loads") else None,
            columns=columns,
            degrees=degrees,
            time_unit=time_unit,
            start=start,
            end=end,
            every=every,
            names=names,
            allow_nonfinite=allow_nonfinite,
            ignore_extra=ignore_extra,
            threads=threads,
            **kwargs,
        )

    run.__name__ = run.__qualname__ = f"{name}_table"
    run.__doc__ = (
        f"``rnea {command}`` on a table: {what}{extra} See the module docstring "
        "for the input kinds and the keywords (the CLI's options)."
    )
    return run


mass_matrix_table = _common(
    "mass_matrix",
    "mass-matrix",
    "q1..qn in; t (when present), M11, M12, ..., Mnn (row-major; kg m^2, ...) out.",
)
gravity_table = _common("gravity", "gravity", "q1..qn in; t (when present), g1..gn out.")
bias_table = _common(
    "bias",
    "bias",
    "q1..qn, qd1..qdn in; t (when present), c1..cn (Coriolis and centripetal, no gravity) out.",
)
_tip_forces = _common(
    "tip_forces",
    "tip-forces",
    "q1..qn and ftip_* columns (or ftip=) in; t (when present), tau1..taun = J^T F_tip out.",
    " Keywords also ftip (6,) and loads.",
)
_forward = _common(
    "forward",
    "forward",
    "q1..qn, qd1..qdn, tau1..taun in; t (when present), "
    "qdd1..qddn out (in degrees with degrees=True).",
    " Keywords also ftip (6,) and loads.",
)


def tip_forces_table(model: Model, table, *, ftip=None, loads=(), **options):
    return _tip_forces(model, table, ftip=ftip, loads=loads, **options)


def forward_table(model: Model, table, *, ftip=None, loads=(), **options):
    return _forward(model, table, ftip=ftip, loads=loads, **options)


tip_forces_table.__doc__ = _tip_forces.__doc__
forward_table.__doc__ = _forward.__doc__


def kinematics_table(
    model: Model,
    table,
    frames,
    *,
    reference: str = "local",
    jacobian: bool = False,
    com: bool = False,
    momentum: bool = False,
    base_velocity: str = "body",
    **options,
):
    """``rnea kinematics`` on a table: q, qd, qdd (a floating base's base_* columns too)
    in; t (when present), then per frame A of ``frames`` A_x..A_qz (its pose in {0}),
    A_wx..A_vz (its twist), A_dwx..A_dvz (its acceleration) in ``reference`` ("local",
    "world" or "aligned"), ``jacobian``'s J_A_{r}_{j}, ``com``'s com_x..com_vz and
    ``momentum``'s h_kx..h_lz out (:mod:`rnea.jobs.kinematics`). ``frames``: names of
    links, named frames or the base (or one comma-separated string). The other keywords
    as the other table functions' (``columns``, ``degrees``, ``names``, ...)."""
    return _run(
        _job("kinematics", "kinematics"),
        model,
        table,
        direct="kinematics" if base_velocity == "body" else None,
        frames=frames,
        reference=reference,
        jacobian=jacobian,
        com=com,
        momentum=momentum,
        base_velocity=base_velocity,
        progress=False,
        **options,
    )


def simulate_table(
    model: Model,
    table,
    q0,
    qd0=None,
    *,
    dt: float = 1e-3,
    ftip=None,
    loads=(),
    base0=None,
    twist0=None,
    columns=None,
    degrees: bool = False,
    time_unit: str = "s",
    start: float | None = None,
    end: float | None = None,
    every: int = 1,
    names: str = "index",
    ignore_extra: bool = False,
    check_unit: bool = True,
):
    """``rnea simulate`` on a table: t and tau1..taun in (each row held until the next
    stamp), integrated by RK4 from ``q0`` (n,), ``qd0`` (n,, default zero; in degrees with
    ``degrees=True``) with substeps of at most ``dt`` s; t, q1..qn, qd1..qdn, qdd1..qddn out
    (a floating base: its pose, twist and twist derivative too, as the command). Stamps in
    seconds that look like ms (a median step >= 0.5 over more than 300 rows) are an error
    unless ``time_unit`` is not "s" or ``check_unit=False``.

    Args:
        model: The robot.
        table: A pandas, polars or pyarrow table (or a dict of columns) with t and
            tau1..taun.
        q0: The joint positions at the first stamp (n,).
        qd0: The joint velocities at the first stamp (n,); default zero.
        dt: The longest RK4 substep, s.
        columns: Column names other than the command's, as a dict
            (``{"q": "{joint}_pos", "t": "stamp"}``) or ``KEY=NAME`` strings.
        ftip: A constant tip wrench (6,) in {n+1} (N m, N), for tables without ftip
            columns.
        loads: Loads as ``NAME=LINK`` strings (columns ``NAME_fx`` .. in {0}).
        base0: A floating base's initial pose (7,): x, y, z, qw, qx, qy, qz.
        twist0: A floating base's initial body twist (6,).
        degrees: Angles in degrees (and deg/s, deg/s^2) instead of radians.
        time_unit: The unit of the time column: "s", "ms", "us" or "ns".
        start: The first time kept, s.
        end: The last time kept, s.
        every: Keep every k-th row.
        names: Output columns by index (``"index"``: tau1..) or by joint name
            (``"joints"``).
        ignore_extra: Read a table with columns for joints past the robot's.
        check_unit: Refuse second stamps that look like milliseconds.

    Returns:
        The same kind of table as ``table``: t, q1..qn, qd1..qdn, qdd1..qddn.

    Raises:
        RneaError: A malformed table, or a motion the integration cannot continue.
    """
    return _run(
        _job("commands", "simulate"),
        model,
        table,
        direct=None if loads else "simulate",
        q0=q0,
        qd0=qd0,
        dt=dt,
        ftip=ftip,
        loads=loads,
        base0=base0,
        twist0=twist0,
        columns=columns,
        degrees=degrees,
        time_unit=time_unit,
        start=start,
        end=end,
        every=every,
        names=names,
        ignore_extra=ignore_extra,
        check_unit=check_unit,
        unit_names=("time_unit='{}'", "check_unit=False"),
    )


__all__ = [
    "bias_table",
    "column_map",
    "forward_table",
    "gravity_table",
    "kinematics_table",
    "mass_matrix_table",
    "simulate_table",
    "tip_forces_table",
    "to_arrow",
    "torques",
]
