"""The regressor tables and the identification of a robot's parameters from logs.

``rnea regressor`` (:func:`regressor_table`) writes Y(q, qd, qdd) row by row (the
columns of :func:`rnea.kernel.regressor.regressor_names`), ``rnea parameters``
(:func:`parameters_table`) the model's pi as a one-row table, and ``rnea identify``
(:func:`identify`) fits pi to measured torques.

Identification. The measured torques tau (columns tau_meas1..n) are stacked over every row
and joint, tau = Y pi + tau_0 (+ the model's joint terms when they are not identified), and
pi solves the least-squares problem over the whole file, streamed: each block of rows is
folded into the triangular factor R of [Y | tau] by a QR of [R; block] (R^T R = Y^T Y, so
memory is flat in the row count and the condition number is not squared as in the normal
equations), with per-joint sums for the residuals. Columns are scaled to unit norm (D, the
column norms of Y) before any rank decision. Then, numpy only:

- the rank r is the number of singular values of R D^-1 above ``rcond`` times the largest;
  the condition number reported is the ratio of the largest to the r-th;
- the identifiable (base) parameters are the first r columns chosen by a column-pivoted QR
  of R D^-1; each of the others is a linear combination of them in its effect on tau, so
  the data determine only the r combinations beta_k = pi_{b_k} + sum_d K_kd pi_d;
- pi = pi_0 + s y with y the minimum-norm least-squares solution of
  R diag(s) y = Q^T (tau - Y pi_0) on its r largest singular directions, s the typical
  size of each parameter (:func:`parameter_scales`): the fit nearest the prior pi_0 (the
  input robot's) in that metric, so every direction the trajectory does not excite keeps
  the prior's value, and a parameter that moves the torques little is not moved much to
  fit them.

Each link's result is checked for physical consistency: the 4x4 pseudo-inertia
(:func:`rnea.kernel.regressor.pseudo_inertia`) positive definite.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from ..errors import RneaError, TrajectoryError
from ..io.columns import ColumnMap
from ..io.outputs import OutputSet
from ..io.writer import TableWriter
from ..kernel import regressor as reg
from ..kernel import terms
from ..kernel.dynamics import BaseState
from ..model import Model
from .table import (
    InputTable,
    TableOptions,
    base_for,
    base_groups,
    check_ftip,
    check_outputs,
    ftip_for,
    refuse_floating,
)

#: Rows of the regressor computed at once (memory: rows x n x 13 n float64).
BLOCK_ROWS = 1024
#: Default relative singular-value threshold below which a direction is not identifiable.
DEFAULT_RCOND = 1e-6


def _blocks(N: int):
    for start in range(0, N, BLOCK_ROWS):
        yield slice(start, min(start + BLOCK_ROWS, N))


def regressor_table(model: Model, source, dest="-", *, friction: bool = False, ftip=None,
                    columns: ColumnMap | None = None, precision: int | None = None,
                    allow_nonfinite: bool = False, threads: int | None = None,
                    ignore_extra: bool = False, options: TableOptions | None = None) -> int:
    """``rnea regressor``: q, qd, qdd columns in; the time column (if any), then
    Y{i}_{j}_{p} (row-major over joint i and parameter {j}_{p}) out; with a tip wrench
    (ftip columns or ``ftip``), also tau_tip1..n = J^T F_tip, so that
    tau = Y pi + tau_tip. A floating base: its pose, body twist and derivative columns
    too; the rows of its residual wrench first (Ybase_mx_{j}_{p} ..., and
    tau_tip_base_mx .. tau_tip_base_fz), its parameters as link 0. ``options``
    (:class:`rnea.jobs.table.TableOptions`): the units and range of the input (Y and tau_tip
    are SI whatever they are); with ``names="joints"`` the torque's index i is its joint's
    name (``Yshoulder_pan_joint_3_mcx``, ``tau_tip_shoulder_pan_joint``). Returns the number
    of rows."""
    from ..io.columns import BASE_OUTPUT

    ftip = check_ftip(ftip, allow_nonfinite)
    check_outputs(model, source, [dest])
    options = options or TableOptions()
    table = InputTable(model, source, ("q", "qd", "qdd") + base_groups(model), ("ftip",),
                       columns=columns, allow_nonfinite=allow_nonfinite,
                       ignore_extra=ignore_extra, options=options)
    n = model.n
    total = 0
    try:
        tip = "ftip" in table.names or ftip is not None
        joint = (list(model.joint_names) if options.names == "joints" else
                 [str(i + 1) for i in range(n)])
        tip_names = ([f"tau_tip_{c}" for c in BASE_OUTPUT] if model.floating else []) + [
            f"tau_tip{'_' if options.names == 'joints' else ''}{joint[i]}" for i in range(n)]
        names = reg.regressor_names(model, friction)
        if options.names == "joints":
            per_row = len(reg.parameter_names(model, friction))
            off = 6 * per_row if model.floating else 0
            names = names[:off] + [f"Y{joint[k // per_row]}_{c.split('_', 1)[1]}"
                                   for k, c in enumerate(names[off:])]
        header = (([table.time_name] if table.time_name else []) + names
                  + (tip_names if tip else []))
        with OutputSet() as out:
            writer = out.add(TableWriter(dest, header, precision))
            for rows in table:
                f = ftip_for(rows, ftip)
                base = base_for(table, rows)
                for s in _blocks(rows["q"].shape[0]):
                    b = None if base is None else BaseState(base.pose[s], base.twist[s],
                                                             base.dtwist[s])
                    fs = None if f is None else (f if f.ndim == 1 else f[s])
                    Y, tau0 = reg.regressor(model, rows["q"][s], rows["qd"][s], rows["qdd"][s],
                                            fs, friction=friction, offset=True, base=b,
                                            threads=threads)
                    block = Y.reshape(Y.shape[0], -1)
                    if tip:
                        block = np.concatenate([block, tau0], axis=1)
                    t = None if rows.t_out is None else rows.t_out[s]
                    writer.write(([] if t is None else [t]) + list(block.T))
                    total += block.shape[0]
    finally:
        table.close()
    return total


def parameters_table(model: Model, dest="-", *, friction: bool = False,
                     precision: int | None = None) -> np.ndarray:
    """``rnea parameters``: pi as a one-row table, columns ``{j}_{p}`` in the order of the
    regressor's (:func:`rnea.kernel.regressor.parameter_names`). Returns pi."""
    pi = reg.parameters(model, friction)
    if dest != "-":
        check_outputs(model, model.source or "", [dest])
    with OutputSet() as out:
        writer = out.add(TableWriter(dest, reg.parameter_names(model, friction), precision))
        writer.write(list(pi[:, None]))
    return pi


# ---------------------------------------------------------------------------------------
# Identification


class Accumulator:
    """The least-squares problem tau = Y pi over every row seen, in flat memory: the
    triangular factor of [Y | tau] (rows stacked over joints) and per joint i the sums
    Y_i^T Y_i, Y_i^T tau_i, tau_i^T tau_i (for the residuals)."""

    def __init__(self, n: int, p: int):
        self.n, self.p = n, p
        self.R = np.zeros((p + 1, p + 1))
        self.YY = np.zeros((n, p, p))
        self.Yt = np.zeros((n, p))
        self.tt = np.zeros(n)
        self.rows = 0

    def add(self, Y: np.ndarray, tau: np.ndarray):
        """Y (N, n, p), tau (N, n)."""
        N = Y.shape[0]
        if not N:
            return
        block = np.concatenate([Y.reshape(N * self.n, self.p), tau.reshape(N * self.n, 1)],
                               axis=1)
        self.R = np.linalg.qr(np.vstack([self.R, block]), mode="r")[:self.p + 1]
        for i in range(self.n):  # one matrix product per joint (einsum would not use BLAS)
            Yi = np.ascontiguousarray(Y[:, i])
            self.YY[i] += Yi.T @ Yi
            self.Yt[i] += Yi.T @ tau[:, i]
            self.tt[i] += tau[:, i] @ tau[:, i]
        self.rows += N


@dataclass
class Identification:
    """The result of :func:`solve`.

    parameters (p,)   the identified pi (the prior's value in unexcited directions)
    prior (p,)        pi_0, the input robot's
    names             the names of pi's entries ({j}_{p})
    rank              r, the number of identifiable combinations
    condition         largest over r-th singular value of the column-scaled regressor
    base              (r,) indices of the base parameters (column-pivoted QR order)
    combinations      per base parameter k, [(coefficient, index)], beta_k = sum of them
                      (the base parameter itself first, coefficient 1)
    base_values (r,)  the identified beta_k
    base_std (r,)     their standard errors, from the residual (noise alike on every joint
                      and row, independent)
    unidentifiable    the indices of the other p - r parameters
    residual_rms (n,) per joint, RMS of tau_meas - (Y pi + known terms), N m or N
    torque_rms (n,)   per joint, RMS of the measured torque (less the known terms)
    rows              rows used
    """

    parameters: np.ndarray
    prior: np.ndarray
    names: list
    rank: int
    condition: float
    base: np.ndarray
    combinations: list
    base_values: np.ndarray
    base_std: np.ndarray
    unidentifiable: np.ndarray
    residual_rms: np.ndarray
    torque_rms: np.ndarray
    rows: int


def _pivoted_qr_order(A: np.ndarray) -> np.ndarray:
    """The column order of a Householder QR with column pivoting (largest remaining norm
    first), and the R factor: (perm, R)."""
    A = np.array(A, dtype=np.float64)
    m, p = A.shape
    perm = np.arange(p)
    for k in range(min(m, p)):
        norms = (A[k:, k:] ** 2).sum(axis=0)
        j = k + int(np.argmax(norms))
        A[:, [k, j]] = A[:, [j, k]]
        perm[[k, j]] = perm[[j, k]]
        x = A[k:, k]
        alpha = np.linalg.norm(x)
        if alpha == 0.0:
            continue
        v = x.copy()
        v[0] += np.copysign(alpha, x[0])
        v /= np.linalg.norm(v)
        A[k:, k:] -= 2.0 * np.outer(v, v @ A[k:, k:])
    return perm, np.triu(A)


def parameter_scales(prior: np.ndarray, n: int, friction: bool) -> np.ndarray:
    """A typical size of each parameter, the weights of the minimum-norm fit (p,): per link
    its mass m, its inertia I = trace(I_o) / 3 and sqrt(m I) for the first moments (the
    prior's; a massless link takes the mean of the others, 1 if none); NaN for the joint
    terms (:func:`solve` takes theirs from the data)."""
    links = prior[:10 * n].reshape(n, 10)
    m = links[:, 0].copy()
    inertia = (links[:, 4] + links[:, 6] + links[:, 9]) / 3.0
    for x in (m, inertia):
        good = x > 0
        x[~good] = x[good].mean() if good.any() else 1.0
    mc = np.sqrt(m * inertia)
    s = np.column_stack([m, mc, mc, mc] + [inertia] * 6).ravel()
    if friction:
        s = np.concatenate([s, np.full(3 * n, np.nan)])
    return s


def solve(acc: Accumulator, prior: np.ndarray, names, rcond: float = DEFAULT_RCOND,
          source=None, scales=None) -> Identification:
    """The minimum-norm fit around ``prior`` of the problem in ``acc`` (see the module
    docstring); ``scales`` (p,) the typical size of each parameter (NaN: from the data, the
    value that alone would explain the RMS torque), the weights of the norm."""
    p = acc.p
    if acc.rows == 0:
        raise TrajectoryError("no data rows to identify from", source)
    R, z = acc.R[:p, :p], acc.R[:p, p]
    D = np.sqrt((R ** 2).sum(axis=0))
    if not (np.isfinite(D).all() and np.isfinite(z).all()):
        raise TrajectoryError("the regressor or the torques are not finite", source)
    # A column of round-off alone (a parameter that moves no torque) is no direction.
    D[D <= 1e-13 * D.max()] = 1.0 if D.max() == 0 else D.max()
    Rs = R / D
    U, S, Vt = np.linalg.svd(Rs)
    r = int((S > rcond * S[0]).sum()) if S[0] > 0 else 0
    if r == 0:
        raise TrajectoryError("the trajectory excites no parameter (the regressor is zero)",
                              source)
    rhs = z - R @ prior
    s = np.full(p, np.nan) if scales is None else np.array(scales, dtype=np.float64)
    data_scale = np.sqrt(acc.tt.sum()) / D
    s[~(s > 0)] = data_scale[~(s > 0)]
    # The least-squares solution nearest the prior in the metric of typical sizes:
    # delta = s y, y the minimum-norm solution of (R diag(s)) y = rhs on the r directions.
    Uw, Sw, Vtw = np.linalg.svd(R * s)
    delta = s * (Vtw[:r].T @ ((Uw[:, :r].T @ rhs) / Sw[:r]))
    pi = prior + delta
    perm, T = _pivoted_qr_order(Rs)
    base, dep = perm[:r], perm[r:]
    K = np.linalg.solve(T[:r, :r], T[:r, r:]) if dep.size else np.zeros((r, 0))
    combinations, values = [], np.empty(r)
    for k in range(r):
        terms_k = [(1.0, int(base[k]))]
        for d in range(dep.size):
            # Scaled coefficients below 1e-9 are round-off, not a dependence.
            if abs(K[k, d]) > 1e-9:
                terms_k.append((float(K[k, d] * D[dep[d]] / D[base[k]]), int(dep[d])))
        combinations.append(terms_k)
        values[k] = sum(c * pi[i] for c, i in terms_k)
    N = acc.rows
    res = np.maximum(acc.tt - 2 * acc.Yt @ pi + np.einsum("p,ipq,q->i", pi, acc.YY, pi), 0.0)
    # Standard errors: Var(c^T pi) = sigma^2 c^T (Y^T Y)^+ c for c in Y's row space, sigma^2
    # the residual variance of the N n stacked equations (noise alike on every joint).
    dof = N * acc.n - r
    sigma2 = res.sum() / dof if dof > 0 else np.nan
    C = np.zeros((r, p))
    for k, combo in enumerate(combinations):
        for c, i in combo:
            C[k, i] = c
    std = np.sqrt(sigma2) * np.linalg.norm((Vt[:r] @ (C / D).T) / S[:r, None], axis=0)
    return Identification(pi, prior, list(names), r, float(S[0] / S[r - 1]), base,
                          combinations, values, std, np.sort(dep),
                          np.sqrt(res / N), np.sqrt(acc.tt / N), N)


def consistency(model: Model, pi: np.ndarray) -> list:
    """Per link, the smallest eigenvalue of its pseudo-inertia (> 0: physically
    consistent), scaled by the largest's magnitude: [(link index, eigmin, eigmax)]."""
    out = []
    for j in range(model.n):
        e = np.linalg.eigvalsh(reg.pseudo_inertia(pi[10 * j:10 * j + 10]))
        out.append((j, float(e[0]), float(e[-1])))
    return out


def _combination_text(names, combo) -> str:
    parts = []
    for c, i in combo:
        if not parts:
            parts.append(names[i])
        else:
            parts.append(f"{'-' if c < 0 else '+'} {abs(c):.6g}*{names[i]}")
    return " ".join(parts)


def report_text(model: Model, result: Identification, source, friction: bool,
                prefix: str) -> str:
    """The identification report (what ``rnea identify`` writes to stderr)."""
    names = result.names
    n = model.n
    lines = [f"rnea identify: {model.name} ({n} joints) from {source}: {result.rows} rows, "
             f"torques {prefix}1..{prefix}{n}, {len(names)} parameters "
             f"(10 per link{', armature, viscous, coulomb per joint' if friction else ''})",
             f"identifiable combinations: {result.rank} of {len(names)}; condition number "
             f"(column-scaled regressor, identifiable part): {result.condition:.6g}"]
    unit = ["N" if k == "prismatic" else "N m" for k in model.kinds]
    lines.append("residual RMS per joint: " + ", ".join(
        f"{model.joint_names[i]} {result.residual_rms[i]:.4g} {unit[i]} "
        f"({100 * result.residual_rms[i] / result.torque_rms[i]:.3g} %)"
        if result.torque_rms[i] > 0 else f"{model.joint_names[i]} {result.residual_rms[i]:.4g}"
        for i in range(n)))
    un = [names[i] for i in result.unidentifiable]
    lines.append(f"not identifiable from this trajectory ({len(un)}; kept at the prior in "
                 f"the unexcited directions): {', '.join(un) if un else 'none'}")
    rows = list(zip(result.combinations, result.base_values, result.base_std))
    alone = [(c, v, e) for c, v, e in rows if len(c) == 1]
    lines.append(f"identifiable alone ({len(alone)}; value +- standard error):")
    lines += [f"  {names[c[0][1]]} = {v:.6g} +- {e:.2g}" for c, v, e in alone]
    mixed = [(c, v, e) for c, v, e in rows if len(c) > 1]
    lines.append(f"identifiable only in combination ({len(mixed)}):")
    lines += [f"  {_combination_text(names, c)} = {v:.6g} +- {e:.2g}" for c, v, e in mixed]
    lines.append("physical consistency (pseudo-inertia 4x4 positive definite):")
    for j, lo, hi in consistency(model, result.parameters):
        ok = lo > 1e-12 * max(abs(hi), 1e-300)
        lines.append(f"  link {j + 1} ({model.link_names[j]}): "
                     f"{'consistent' if ok else 'NOT physically consistent'} "
                     f"(pseudo-inertia eigenvalues {lo:.4g} .. {hi:.4g})")
    return "\n".join(lines) + "\n"


def identified_description(model: Model, pi: np.ndarray, friction: bool,
                           warnings: list) -> dict:
    """The robot description of ``model`` with its parameters replaced by ``pi``: each
    link's G from its ten (in its own frame, which stays where it was), and with
    ``friction`` the joint terms (a negative value, which no joint has, written as 0 with a
    line in ``warnings``)."""
    d = model.to_dict()
    n = model.n
    for j in range(n):
        G = reg.spatial_inertia(pi[10 * j:10 * j + 10])
        low = np.linalg.eigvalsh(G).min()
        if low < -1e-9 * max(1.0, np.abs(G).max()):
            raise RneaError(f"the identified inertia of link {j + 1} ({model.link_names[j]}) "
                            f"is not positive semi-definite (smallest eigenvalue {low:.3g}): no "
                            "robot file can hold it; excite the robot more or raise --rcond")
        d["links"][j]["G"] = G.tolist()
    if friction:
        for i in range(n):
            link = d["links"][i]
            for k, key in enumerate(reg.JOINT_TERM_NAMES):
                value = float(pi[10 * n + 3 * i + k])
                if value < 0:
                    warnings.append(f"{i + 1}_{key} identified as {value:.4g} < 0: written "
                                    "as 0")
                    value = 0.0
                link.pop(key, None)
                if value:
                    link[key] = value
            if link.get("coulomb") and model.coulomb_velocity[i] != 0.01:
                link["coulomb_velocity"] = float(model.coulomb_velocity[i])
    if d.get("description") is not None:
        d["description"] = (f"{d['description']} (parameters identified by rnea identify)"
                            if d["description"] else "parameters identified by rnea identify")
    return d


def identify(model: Model, source, dest, *, tau: str = "tau_meas", friction: bool = False,
             ftip=None, columns: ColumnMap | None = None, rcond: float = DEFAULT_RCOND,
             report=None, threads: int | None = None, ignore_extra: bool = False,
             options: TableOptions | None = None) -> Identification:
    """``rnea identify``: fit the parameters of ``model`` to the measured torques
    ``{tau}1..{tau}n`` of ``source`` (with q, qd, qdd; ftip columns or ``ftip`` if the
    robot pushes on its environment), write the identified robot as YAML to ``dest`` and
    the report to ``report`` (a path, or None for stderr).

    Without ``friction``, the model's joint terms (armature, viscous, Coulomb) are taken as
    known and subtracted from the measurements; with it they are identified too.
    ``options`` (:class:`rnea.jobs.table.TableOptions`): the units and the range of rows of
    the log (``names`` has no use here: nothing per joint is written).
    """
    import contextlib

    from ..io.outputs import atomic_path
    from ..model import parse_yaml
    from ..model.yaml_writer import to_yaml

    refuse_floating(model, "identify")
    if not rcond > 0 or not rcond < 1:
        raise RneaError(f"--rcond must be in (0, 1), got {rcond!r}")
    if not tau or not tau.replace("_", "a").isalnum():
        raise RneaError(f"--tau: expected a column prefix (letters, digits, _), got {tau!r}")
    ftip = check_ftip(ftip)
    files = [o for o in (dest, report) if o not in (None, "-")]
    check_outputs(model, source, files)
    n = model.n
    try:
        table = InputTable(model, source, ("q", "qd", "qdd", tau), ("ftip",), columns=columns,
                           ignore_extra=ignore_extra, options=options)
    except TrajectoryError as exc:
        if f" {tau}1" not in exc.message:
            raise
        hint = (f"(--tau PREFIX reads measured torques named PREFIX1..PREFIX{n}; --columns "
                "maps the others)")
        raise TrajectoryError(exc.message.replace("(map other names with --columns)", hint),
                              exc.source, exc.where) from None
    p = 13 * n if friction else 10 * n
    acc = Accumulator(n, p)
    try:
        for rows in table:
            f = ftip_for(rows, ftip)
            for s in _blocks(rows["q"].shape[0]):
                q, qd, qdd = rows["q"][s], rows["qd"][s], rows["qdd"][s]
                Y = reg.regressor(model, q, qd, qdd, friction=friction, threads=threads)
                t = rows[tau][s].copy()
                if f is not None:
                    t -= terms.tip_torques(model, q, f if f.ndim == 1 else f[s],
                                           threads=threads)
                if not friction and model.has_joint_terms:
                    t -= model.armature * qdd + terms.friction_torques(model, qd)
                acc.add(Y, t)
    finally:
        table.close()
    names = reg.parameter_names(model, friction)
    prior = reg.parameters(model, friction)
    result = solve(acc, prior, names, rcond, table.source,
                   parameter_scales(prior, n, friction))
    warnings: list[str] = []
    rep = report_text(model, result, table.source, friction, tau)
    try:
        d = identified_description(model, result.parameters, friction, warnings)
    except RneaError as exc:
        # No robot file can hold the result: one line, nothing written.
        raise RneaError(f"{exc.message} ({result.rank} identifiable combinations of "
                        f"{len(names)}, condition number {result.condition:.3g})",
                        table.source) from None
    text = to_yaml(d)
    parse_yaml(text, dest if dest != "-" else "<stdout>")  # what we write must load as is
    rep += "".join(f"warning: {w}\n" for w in warnings)
    if report in (None, "-"):
        sys.stderr.write(rep)
    with contextlib.ExitStack() as stack:  # both files, or neither
        for path, content in ((dest, text), (report, rep)):
            if path in (None, "-"):
                continue
            tmp = stack.enter_context(atomic_path(path))
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(content)
    if dest == "-":
        sys.stdout.write(text)
    return result


__all__ = ["Accumulator", "Identification", "identify", "parameters_table",
           "regressor_table", "report_text", "solve"]
