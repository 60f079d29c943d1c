"""How well a robot predicts measured joint torques (``rnea validate``).

:func:`torque_metrics` compares measured and predicted torques joint by joint;
:class:`MetricsAccumulator` does the same over a stream of row blocks in flat memory (per
joint: the count, the means and the centred sums of squares of the measured torque and of
the residual, merged block by block as Chan et al. do, and the largest residual), so a file
of any length is validated at the speed of ``rnea torques``.

Per joint j, with residual e = tau_meas - tau_pred over the N rows:

- ``rms``: sqrt(mean(e^2)), N m (N for a prismatic joint);
- ``max``: max |e|;
- ``bias``: mean(e);
- ``r2``: 1 - sum(e^2) / sum((tau_meas - mean(tau_meas))^2), the share of the measured
  torque's variance the prediction explains (1 perfect, 0 no better than the mean, below 0
  worse); NaN when the measured torque is constant;
- ``nrms``: rms / sqrt(mean(tau_meas^2)), the residual relative to the measured torque's
  RMS (0 perfect, 1 as large as the torque itself); NaN when the measured torque is 0.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError
from ..io.columns import ColumnMap
from ..model import Model
from .table import (
    InputTable,
    TableOptions,
    check_ftip,
    check_outputs,
    ftip_for,
    refuse_floating,
    said_returned,
    takes_options,
)

#: Rows kept for the plots, at most (every k-th row, k doubling as the logs go on).
PLOT_ROWS = 4000
#: Report formats, by the suffix of the report's file name.
REPORT_FORMATS = (".html", ".htm", ".md", ".json")


@dataclass
class TorqueMetrics:
    """Per-joint agreement of predicted with measured torques; every array (n,).

    rows           the rows compared
    rms            RMS of the residual tau_meas - tau_pred (N m or N)
    max            largest |residual|
    bias           mean residual
    r2             coefficient of determination, 1 - SS_res / SS_tot
    nrms           rms / RMS of the measured torque
    measured_rms   RMS of the measured torque
    """

    rows: int
    rms: np.ndarray
    max: np.ndarray
    bias: np.ndarray
    r2: np.ndarray
    nrms: np.ndarray
    measured_rms: np.ndarray

    def as_dict(self, names=None) -> dict:
        """JSON-ready: {"rows": N, "joints": [{"joint": name, "rms": ..., ...}, ...]}
        (NaN as None); ``names`` the joints' names (default 1..n)."""
        n = self.rms.shape[0]
        names = list(names) if names is not None else [str(i + 1) for i in range(n)]

        def num(x):
            x = float(x)
            return None if not np.isfinite(x) else x

        keys = ("rms", "max", "bias", "r2", "nrms", "measured_rms")
        return {
            "rows": int(self.rows),
            "joints": [
                {"joint": names[j], **{k: num(getattr(self, k)[j]) for k in keys}} for j in range(n)
            ],
        }


class MetricsAccumulator:
    """:func:`torque_metrics` over blocks of rows: :meth:`add` each block, :meth:`result`
    at the end. Memory and precision do not depend on the row count (each block's mean and
    centred sum of squares, merged)."""

    def __init__(self, n: int):
        self.n = n
        self.rows = 0
        self._m_mean = np.zeros(n)  # measured torque: mean, centred sum of squares
        self._m_ss = np.zeros(n)
        self._e_mean = np.zeros(n)  # residual: mean, centred sum of squares
        self._e_ss = np.zeros(n)
        self._max = np.zeros(n)
        self._nan = np.zeros(n, dtype=bool)

    @staticmethod
    def _merge(mean, ss, na, block):
        nb = block.shape[0]
        bm = block.mean(axis=0)
        bss = ((block - bm) ** 2).sum(axis=0)
        tot = na + nb
        d = bm - mean
        return mean + d * (nb / tot), ss + bss + d * d * (na * nb / tot)

    def add(self, measured, predicted):
        """One block: measured and predicted torques, (rows, n) each."""
        m = np.asarray(measured, dtype=np.float64)
        p = np.asarray(predicted, dtype=np.float64)
        if m.ndim == 1:
            m, p = m[:, None], p[:, None]
        if m.shape != p.shape or m.shape[1] != self.n:
            raise ValueError(
                f"measured {m.shape} and predicted {p.shape} must both be (rows, {self.n})"
            )
        if not m.shape[0]:
            return
        e = m - p
        self._m_mean, self._m_ss = self._merge(self._m_mean, self._m_ss, self.rows, m)
        self._e_mean, self._e_ss = self._merge(self._e_mean, self._e_ss, self.rows, e)
        a = np.abs(e)
        self._nan |= np.isnan(a).any(axis=0)
        self._max = np.fmax(self._max, np.nanmax(a, axis=0) if a.size else 0.0)
        self.rows += m.shape[0]

    def result(self) -> TorqueMetrics:
        N = self.rows
        if N == 0:
            nan = np.full(self.n, np.nan)
            return TorqueMetrics(0, nan, nan.copy(), nan.copy(), nan.copy(), nan.copy(), nan.copy())
        sse = self._e_ss + N * self._e_mean**2  # sum of e^2
        smm = self._m_ss + N * self._m_mean**2  # sum of tau_meas^2
        rms = np.sqrt(sse / N)
        mrms = np.sqrt(smm / N)
        with np.errstate(divide="ignore", invalid="ignore"):
            r2 = np.where(self._m_ss > 0, 1.0 - sse / self._m_ss, np.nan)
            nrms = np.where(mrms > 0, rms / mrms, np.nan)
        mx = np.where(self._nan, np.nan, self._max)
        return TorqueMetrics(N, rms, mx, self._e_mean.copy(), r2, nrms, mrms)


def torque_metrics(measured, predicted) -> TorqueMetrics:
    """Per-joint RMS, max, bias, R^2 and normalised RMS of ``measured - predicted`` (see the
    module docstring).

    Args:
        measured: The measured torques (rows, n), N m (or N for a prismatic joint).
        predicted: The predicted torques, likewise.

    Returns:
        The figures per joint (a :class:`TorqueMetrics`)."""
    m = np.asarray(measured, dtype=np.float64)
    acc = MetricsAccumulator(1 if m.ndim == 1 else m.shape[1])
    acc.add(m, predicted)
    return acc.result()


class Decimated:
    """A bounded, evenly spaced sample of a stream of rows: every ``stride``-th row, the
    stride doubling whenever more than ``limit`` rows are held (so between limit/2 and
    limit rows of any stream longer than ``limit``, spread over all of it)."""

    def __init__(self, limit: int = PLOT_ROWS):
        self.limit = limit
        self.stride = 1
        self.seen = 0
        self.parts: list[tuple] = []  # (row indices, arrays...)

    def add(self, *arrays):
        """One block: arrays with the same rows (rows, ...)."""
        N = arrays[0].shape[0]
        idx = self.seen + np.arange(N)
        keep = idx % self.stride == 0
        self.parts.append((idx[keep], *tuple(a[keep] for a in arrays)))
        self.seen += N
        while sum(p[0].size for p in self.parts) > self.limit:
            self.stride *= 2
            self.parts = [tuple(a[p[0] % self.stride == 0] for a in p) for p in self.parts]

    def arrays(self) -> list:
        """[row indices, arrays...] concatenated (the rows kept, in order)."""
        if not self.parts:
            return []
        return [np.concatenate([p[k] for p in self.parts]) for k in range(len(self.parts[0]))]


@dataclass
class Validation:
    """The result of :func:`validate`.

    robot, prior_robot   the names of the robot validated and of the prior (or None)
    sources              the logs, in order; ``rows_per_source`` the rows of each
    joints, units        per joint: its name and the torque's unit (N m, or N)
    metrics              :class:`TorqueMetrics` of the robot's prediction
    prior_metrics        the same for the prior robot (None without one)
    sample               the rows kept for the plots: dict of ``row`` (N,), ``t`` (N,) or
                         None, ``measured``, ``predicted``, ``prior`` (N, n; prior None)
    warnings             (source, line) pairs: what the run chose (notes) and warns about
    """

    robot: str
    prior_robot: str | None
    sources: list
    rows_per_source: list
    joints: list
    units: list
    metrics: TorqueMetrics
    prior_metrics: TorqueMetrics | None
    sample: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    def as_dict(self) -> dict:
        """JSON-ready (without the sample)."""
        return {
            "robot": self.robot,
            "prior": self.prior_robot,
            "sources": [str(s) for s in self.sources],
            "rows": [int(r) for r in self.rows_per_source],
            "metrics": self.metrics.as_dict(self.joints),
            "prior_metrics": (
                None if self.prior_metrics is None else self.prior_metrics.as_dict(self.joints)
            ),
        }


def force_rows(model: Model) -> tuple[list, list]:
    """(names, units) of the torque rows of ``model``'s coordinates, one per measured
    column: the joints' names for trivial coordinates; else one per independent scalar
    joint (its master's force, mimics' included) and a ball NAME's three, ``NAME_mx`` ..
    ``NAME_mz`` (N m); N for a prismatic joint, else N m."""
    from ..io.columns import BALL_COMPONENTS, user_joints

    names, units = [], []
    for name, _, kind, k in user_joints(model):
        if kind == "ball":
            names += [f"{name}_{c}" for c in BALL_COMPONENTS["tau"]]
            units += ["N m"] * 3
        else:
            names.append(name)
            units.append("N" if model.kinds[k] == "prismatic" else "N m")
    return names, units


def _check_prior(model: Model, prior: Model | None):
    if prior is None:
        return
    refuse_floating(prior, "validate")
    if prior.n != model.n or prior.coordinates.nv != model.coordinates.nv:
        raise RneaError(
            f"`prior` {prior.name} has {prior.n} joints, {model.name} has "
            f"{model.n}: the prior must be the same robot",
            prior.source or None,
            params=("prior",),
        )


def refuse_coordinate_scale(model: Model, scale):
    """A one-line error for an effort scale (``effort_scale`` or the robot's
    transmissions) on mimic or ball joints: it is per kernel joint, the measured columns
    per independent joint."""
    if scale is not None and not model.coordinates.trivial:
        raise RneaError(
            f"`effort_scale` (or the robot's transmissions) with mimic or ball joints "
            f"({model.name}): give the measured columns as torques",
            params=("effort_scale",),
        )


def _label(model: Model) -> str:
    """How a robot is named in the outputs: as given (a built-in's name, or its file)."""
    return model.source or model.name


def _report_format(report) -> str | None:
    if report in (None, "-"):
        return None
    ext = os.path.splitext(str(report))[1].lower()
    if ext not in REPORT_FORMATS:
        raise RneaError(
            f"`report`: expected a .html, .md or .json file name, got '{report}'",
            params=("report",),
        )
    return ext


def measured_torques(model: Model, source, tau: str, columns, ignore_extra, options, derive):
    """The :class:`InputTable` of a log with q (qd, qdd unless ``derive``) and the measured
    torques ``{tau}1..{tau}n``; a missing torque column says how to name them."""
    if not tau or not tau.replace("_", "a").isalnum():
        raise RneaError(
            f"`tau`: expected a column prefix (letters, digits, _), got {tau!r}", params=("tau",)
        )
    try:
        return InputTable(
            model,
            source,
            (("q",) if derive else ("q", "qd", "qdd")) + (tau,),
            ("ftip",),
            columns=columns,
            ignore_extra=ignore_extra,
            options=options,
            derive_hint=derive is None,
        )
    except TrajectoryError as exc:
        if f" {tau}1" not in exc.message:
            raise
        count = len(force_rows(model)[0])
        hint = (
            f"(`tau` PREFIX reads measured torques named PREFIX1..PREFIX{count}; "
            "`columns` maps the others)"
        )
        raise TrajectoryError(
            exc.message.replace("(map other names with `columns`)", hint),
            exc.source,
            exc.where,
            params=(*exc.params, "tau", "columns"),
        ) from None


@said_returned
@takes_options
def validate(
    model: Model,
    sources,
    *,
    prior: Model | None = None,
    tau: str = "tau_meas",
    columns: ColumnMap | None = None,
    derive=None,
    ftip=None,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
    effort_scale=None,
    report=None,
    plot_dir=None,
    warnings: list | None = None,
    plot_rows: int = PLOT_ROWS,
) -> Validation:
    """``rnea validate``: compare the torques ``model`` predicts along each log of
    ``sources`` (q, qd, qdd, or t and q with ``derive``, a
    :class:`rnea.jobs.differentiate.Derivation`; ftip columns or a constant ``ftip``) with the
    measured ``{tau}1..{tau}n`` columns, per joint (:class:`TorqueMetrics`, over all the logs
    together), and those of ``prior`` beside them when given.

    The predicted torque is :func:`rnea.kernel.dynamics.inverse_dynamics` (rigid body and
    the model's joint terms: armature, friction). ``effort_scale``: the measured columns
    are efforts (motor currents, say), tau = effort * scale per joint: "robot" (the robot's
    transmissions), n numbers or NAME=VALUE pairs as :func:`rnea.effort_scale` takes them;
    None: the robot's transmissions when it has any (said in a note, as ``identify`` does),
    else they are joint torques.
    ``options``: the units and range of the logs (:class:`rnea.jobs.table.TableOptions`).
    ``report``: a file (.html: one self-contained page with the plots, .md, .json);
    ``plot_dir``: a directory for one PNG per joint (tau{i}.png: measured, predicted and
    residual). Both need matplotlib for the plots (the ``plot`` extra), drawn from at most
    ``plot_rows`` evenly spaced rows; the metrics use every row. ``warnings``: a list that
    gets (source, message) for what the derivation chose and warns about (its notes and
    warnings, :func:`rnea.jobs.differentiate.derive`). Nothing is written unless the whole
    run succeeds.

    Args:
        model: The robot whose predictions are judged.
        sources: The logs (paths, ``-`` for stdin, or tables), each with q, qd, qdd (or t
            and q with ``derive``) and the measured torque columns.
        prior: A second robot to judge beside it (the prior of an identification).
        tau: The measured columns' prefix: ``{tau}1..{tau}n``.
        columns: Other column names (a :class:`rnea.io.columns.ColumnMap`).
        derive: qd and qdd from t and q (a :class:`rnea.jobs.differentiate.Derivation`).
        ftip: A constant tip wrench (6,) in {n+1}, for logs without ftip columns.
        threads: Threads for the compiled core.
        ignore_extra: Read logs with columns for joints past the robot's.
        options: The logs' units and range (a :class:`rnea.jobs.table.TableOptions`).
        effort_scale: The measured columns are efforts: "robot", n numbers or NAME=VALUE
            pairs (see :func:`rnea.effort_scale`); None: the robot's transmissions.
        report: A report file (.html, .md or .json), or None.
        plot_dir: A directory for one PNG per joint, or None.
        warnings: A list that also gets the (source, message) pairs.
        plot_rows: The most rows the plots draw.

    Returns:
        The metrics per joint, the prior's, and what the run chose and warns about (a
        :class:`Validation`).

    Raises:
        RneaError: A log that cannot be read or has no rows, or an output that cannot be
            written (nothing is written then).
    """
    from ..kernel import dynamics
    from .torques import with_derivatives

    refuse_floating(model, "validate")
    _check_prior(model, prior)
    sources = [sources] if isinstance(sources, (str, os.PathLike)) else list(sources)
    if not sources:
        raise RneaError("no log to validate on")
    fmt = _report_format(report)
    if fmt in (".html", ".htm") or plot_dir is not None:
        require_matplotlib("`plot_dir` and an HTML `report`", ("plot_dir", "report"))
    ftip = check_ftip(ftip)
    joints, units = force_rows(model)
    n = len(joints)
    sc = None
    if effort_scale is not None:
        from ..model.transmission import effort_scale as scales

        sc = scales(model, effort_scale)
        refuse_coordinate_scale(model, sc)
    else:
        from ..model.transmission import robot_scale, scale_note

        sc = robot_scale(model)
        refuse_coordinate_scale(model, sc)
        if sc is not None and warnings is not None:
            from .differentiate import Note

            warnings.append(
                (", ".join(map(str, sources)), Note(scale_note(model, sc), ("effort_scale",)))
            )
    outputs = [] if report in (None, "-") else [report]
    for src in sources:
        check_outputs(model, src, outputs)
    acc, acc0 = MetricsAccumulator(n), (MetricsAccumulator(n) if prior is not None else None)
    sample = Decimated(plot_rows)
    rows_per, timed = [], True
    for src in sources:
        table = measured_torques(model, src, tau, columns, ignore_extra, options, derive)
        said = []
        count = 0
        try:
            timed &= table.time_name is not None
            for rows in with_derivatives(table, derive, said):
                q, qd, qdd = rows["q"], rows["qd"], rows["qdd"]
                if not q.shape[0]:
                    continue
                f = ftip_for(rows, ftip)
                meas = rows[tau] if sc is None else rows[tau] * sc
                pred = dynamics.inverse_dynamics(model, q, qd, qdd, f, threads=threads)
                acc.add(meas, pred)
                arrays = [rows.t if rows.t is not None else np.full(q.shape[0], np.nan), meas, pred]
                if prior is not None:
                    p0 = dynamics.inverse_dynamics(prior, q, qd, qdd, f, threads=threads)
                    acc0.add(meas, p0)
                    arrays.append(p0)
                sample.add(*arrays)
                count += q.shape[0]
        finally:
            table.close()
        if warnings is not None:
            warnings.extend((table.source, w) for w in said)
        if count == 0:
            raise TrajectoryError("no data rows to validate on", table.source)
        rows_per.append(count)
    kept = sample.arrays()
    result = Validation(
        _label(model),
        None if prior is None else _label(prior),
        [str(s) for s in sources],
        rows_per,
        joints,
        units,
        acc.result(),
        None if acc0 is None else acc0.result(),
        {
            "row": kept[0],
            "t": kept[1] if timed and len(sources) == 1 else None,
            "measured": kept[2],
            "predicted": kept[3],
            "prior": kept[4] if prior is not None else None,
        },
    )
    write_outputs(result, report, plot_dir)
    return result


# ---------------------------------------------------------------------------------------
# Outputs: the text table, the plots, the report


def require_matplotlib(what: str, params: tuple = ()):
    """An error unless matplotlib is there: ``what`` needs it (naming ``params``)."""
    try:
        import matplotlib  # noqa: F401  (only whether it is there)
    except ImportError:
        raise RneaError(
            f"{what} need matplotlib, which is not installed: pip install 'rnea[plot]'",
            params=params,
        ) from None


def metrics_table(v: Validation):
    """The per-joint table (a :class:`rnea.io.report.Table`): the robot's figures, and
    the prior's beside them."""
    from ..io.report import Table

    header = ["joint", "unit", "measured RMS", "RMS", "max", "R^2", "NRMS"]
    if v.prior_metrics is not None:
        header += ["prior RMS", "prior max", "prior R^2", "prior NRMS"]
    m, p = v.metrics, v.prior_metrics
    rows = []
    for j, name in enumerate(v.joints):
        row = [name, v.units[j], m.measured_rms[j], m.rms[j], m.max[j], m.r2[j], m.nrms[j]]
        if p is not None:
            row += [p.rms[j], p.max[j], p.r2[j], p.nrms[j]]
        rows.append(row)
    return Table(header, rows, "measured vs predicted torque, per joint")


def summary_text(v: Validation) -> str:
    """What ``rnea validate`` prints: a line on the data, then the per-joint table."""
    from ..io.report import cell_text

    t = metrics_table(v)
    total = sum(v.rows_per_source)
    files = ", ".join(v.sources) if len(v.sources) <= 3 else f"{len(v.sources)} logs"
    lines = [
        f"rnea validate: {v.robot} on {files}: {total} rows"
        + (f"; prior {v.prior_robot}" if v.prior_robot else "")
    ]
    cells = [[str(h) for h in t.header]] + [[cell_text(c, 4) for c in r] for r in t.rows]
    widths = [max(len(r[k]) for r in cells) for k in range(len(t.header))]
    for r in cells:
        lines.append(
            "  ".join(
                c.ljust(w) if k < 2 else c.rjust(w) for k, (c, w) in enumerate(zip(r, widths))
            ).rstrip()
        )
    return "\n".join(lines) + "\n"


def joint_figure(v: Validation, j: int):
    """Joint ``j``'s figure: measured and predicted torque (and the prior's), and below the
    residual, against time (one log with a time column) or the row."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = v.sample
    x = s["t"] if s["t"] is not None else s["row"]
    fig, (a, b) = plt.subplots(
        2, 1, figsize=(8, 4.6), dpi=90, sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    unit = v.units[j]
    a.plot(x, s["measured"][:, j], lw=1.6, color="0.65", label="measured")
    a.plot(x, s["predicted"][:, j], lw=0.9, color="C0", label=f"{v.robot}")
    b.plot(
        x,
        s["measured"][:, j] - s["predicted"][:, j],
        lw=0.7,
        color="C0",
        label=f"{v.robot}: RMS {v.metrics.rms[j]:.3g} {unit}",
    )
    if s["prior"] is not None:
        a.plot(x, s["prior"][:, j], lw=0.8, color="C1", alpha=0.8, label=f"prior {v.prior_robot}")
        b.plot(
            x,
            s["measured"][:, j] - s["prior"][:, j],
            lw=0.6,
            color="C1",
            alpha=0.7,
            label=f"prior: RMS {v.prior_metrics.rms[j]:.3g} {unit}",
        )
    a.set_title(
        f"{v.joints[j]}: R^2 {v.metrics.r2[j]:.3f}, NRMS {v.metrics.nrms[j]:.3f}", fontsize=10
    )
    a.set_ylabel(f"torque [{unit}]")
    b.set_ylabel(f"residual [{unit}]")
    b.axhline(0.0, color="0.6", lw=0.5)
    b.set_xlabel("t [s]" if s["t"] is not None else "row")
    for ax in (a, b):
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def figures(v: Validation) -> list[bytes]:
    """One PNG per joint (:func:`joint_figure`)."""
    from ..io.report import png_bytes

    return [png_bytes(joint_figure(v, j)) for j in range(len(v.joints))]


def report_sections(v: Validation, pngs=None, paths=None) -> list:
    """The report's sections (:class:`rnea.io.report.Section`); ``pngs``: the joints'
    figures, ``paths``: where a Markdown report links them from."""
    from ..io.report import Figure, Section

    total = sum(v.rows_per_source)
    facts = [
        f"robot: {v.robot}",
        f"rows: {total} from {len(v.sources)} log{'s' if len(v.sources) > 1 else ''}",
    ]
    facts += [f"{s}: {r} rows" for s, r in zip(v.sources, v.rows_per_source)]
    if v.prior_robot:
        facts.append(f"prior: {v.prior_robot}")
    sections = [
        Section("Data", [facts]),
        Section(
            "Per joint",
            [
                "residual = measured - predicted torque; R^2 = 1 - SS_res / SS_tot (1: "
                "perfect, 0: no better than the mean); NRMS = RMS of the residual / RMS "
                "of the measured torque.",
                metrics_table(v),
            ],
        ),
    ]
    if pngs:
        sections.append(
            Section(
                "Plots",
                [
                    Figure(
                        png,
                        f"{name}: measured, predicted and residual torque",
                        None if paths is None else paths[j],
                    )
                    for j, (png, name) in enumerate(zip(pngs, v.joints))
                ],
            )
        )
    return sections


def write_outputs(v: Validation, report=None, plot_dir=None):
    """The plots (``plot_dir``/tau{i}.png) and the report, all or none."""
    import contextlib
    import json

    from ..io.outputs import atomic_path
    from ..io.report import html_report, markdown_report

    fmt = _report_format(report)
    if fmt is None and plot_dir is None:
        return
    pngs = figures(v) if (plot_dir is not None or fmt in (".html", ".htm")) else None
    files = {}
    names = [f"tau{j + 1}.png" for j in range(len(v.joints))]
    if plot_dir is not None:
        files.update({os.path.join(plot_dir, f): png for f, png in zip(names, pngs)})
    if fmt is not None:
        title = f"rnea validate: {v.robot}"
        if fmt == ".json":
            text = json.dumps(v.as_dict(), indent=1) + "\n"
        elif fmt == ".md":
            rel = None
            if plot_dir is not None:
                base = os.path.dirname(os.path.abspath(report))
                rel = [
                    os.path.relpath(os.path.join(os.path.abspath(plot_dir), f), base) for f in names
                ]
            text = markdown_report(title, report_sections(v, pngs if rel else None, rel))
        else:
            text = html_report(title, report_sections(v, pngs))
        files[report] = text.encode("utf-8")
    made = False
    if plot_dir is not None and not os.path.isdir(plot_dir):
        parent = os.path.dirname(os.path.abspath(plot_dir))
        if not os.path.isdir(parent):
            raise RneaError(
                f"cannot create the plot directory: {parent} does not exist", str(plot_dir)
            )
        os.mkdir(plot_dir)
        made = True
    try:
        with contextlib.ExitStack() as stack:  # every file, or none
            for path, data in files.items():
                tmp = stack.enter_context(atomic_path(path, suffix=os.path.splitext(path)[1]))
                with open(tmp, "wb") as fh:
                    fh.write(data)
    except BaseException:
        if made:
            import shutil

            shutil.rmtree(plot_dir, ignore_errors=True)
        raise


__all__ = [
    "Decimated",
    "MetricsAccumulator",
    "TorqueMetrics",
    "Validation",
    "figures",
    "joint_figure",
    "metrics_table",
    "report_sections",
    "summary_text",
    "torque_metrics",
    "validate",
    "write_outputs",
]
