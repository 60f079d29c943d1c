"""The regressor tables and the identification of a robot's parameters from logs.

``rnea regressor`` (:func:`regressor_table`) writes Y(q, qd, qdd) row by row (the
columns of :func:`rnea.kernel.regressor.regressor_names`), ``rnea parameters``
(:func:`parameters_table`) the model's pi as a one-row table, and ``rnea identify``
(:func:`identify`) fits pi to measured torques.

Identification. The measured torques tau (columns tau_meas1..n) are stacked over every row
and joint, tau = Y pi + tau_0 (+ the model's joint terms when they are not identified), and
pi is fitted over every row of every log, streamed: per joint i, each block of rows is
folded into the triangular factor R_i of [Y_i | tau_i] (over the columns that can move
joint i, :func:`joint_support`) by a QR of [R_i; block], and the R_i stacked give the
factor R of the whole problem (R^T R = Y^T Y, so memory is flat in the row count and the
condition number is not squared as in the normal equations). Columns are scaled to unit
norm (D, the column norms of Y) before any rank decision. Then:

- the rank r is the number of singular values of R D^-1 above ``rcond`` times the largest;
  the condition number reported is the ratio of the largest to the r-th;
- the identifiable (base) parameters are the first r columns chosen by a column-pivoted QR
  of R D^-1; each of the others is a linear combination of them in its effect on tau, so
  the data determine only the r combinations beta_k = pi_{b_k} + sum_d K_kd pi_d;
- ``method="ols"`` (:func:`solve`): pi = pi_0 + s y with y the minimum-norm least-squares
  solution of R diag(s) y = Q^T (tau - Y pi_0) on its r largest singular directions, s the
  typical size of each parameter (:func:`parameter_scales`): the fit nearest the prior pi_0
  (the input robot's) in that metric, every direction the trajectory does not excite at the
  prior's value. Nothing keeps a link a physical body: the report says which are not, and
  a link whose spatial inertia is not even positive semi-definite fails the run (the
  report is written, the robot is not);
- ``method="consistent"`` (the default): the same least squares, with every link's
  pseudo-inertia positive semi-definite and the armature and friction coefficients >= 0,
  plus ``prior_weight`` times the distance to the prior in the same metric
  (:mod:`rnea.jobs.consistent`: a small semidefinite program on R, whatever the row
  count, solved by a barrier method). Where the plain fit is consistent the two
  agree (to the prior term's pull, about ``prior_weight`` over the direction's share of
  the torques).

Each link's result is checked for physical consistency: the 4x4 pseudo-inertia
(:func:`rnea.kernel.regressor.pseudo_inertia`) positive semi-definite.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from ..errors import RneaError, TrajectoryError, reword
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
    said_returned,
    takes_options,
)

#: Rows of the regressor computed at once (memory: rows x n x 13 n float64).
BLOCK_ROWS = 1024
#: Rows folded into the identification's factors at once (larger blocks: fewer, faster QRs;
#: memory rows x n x 13 n float64, 21 MB for 7 joints).
FIT_BLOCK_ROWS = 4096
#: Default relative singular-value threshold below which a direction is not identifiable.
DEFAULT_RCOND = 1e-6


def _blocks(N: int):
    for start in range(0, N, BLOCK_ROWS):
        yield slice(start, min(start + BLOCK_ROWS, N))


@takes_options
def regressor_table(
    model: Model,
    source,
    dest="-",
    *,
    friction: bool = False,
    ftip=None,
    columns: ColumnMap | None = None,
    precision: int | None = None,
    allow_nonfinite: bool = False,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
) -> int:
    """``rnea regressor``: q, qd, qdd columns in; the time column (if any), then
    Y{i}_{j}_{p} (row-major over joint i and parameter {j}_{p}) out; with a tip wrench
    (ftip columns or ``ftip``), also tau_tip1..n = J^T F_tip, so that
    tau = Y pi + tau_tip. A floating base: its pose, body twist and derivative columns
    too; the rows of its residual wrench first (Ybase_mx_{j}_{p} ..., and
    tau_tip_base_mx .. tau_tip_base_fz), its parameters as link 0. ``options``
    (:class:`rnea.jobs.table.TableOptions`): the units and range of the input (Y and tau_tip
    are SI whatever they are); with ``names="joints"`` the torque's index i is its joint's
    name (``Yshoulder_pan_joint_3_mcx``, ``tau_tip_shoulder_pan_joint``). Returns the number
    of rows.

    Mimic or ball joints: the rows of the coordinates' forces (P^T Y; :func:`rnea.regressor`),
    i counting the independent joints, a ball NAME's three rows ``YNAME_mx_{j}_{p}`` ..
    (``tau_tip_NAME_mx`` ..)."""
    from ..io.columns import BASE_OUTPUT

    ftip = check_ftip(ftip, allow_nonfinite)
    check_outputs(model, source, [dest])
    table = InputTable(
        model,
        source,
        ("q", "qd", "qdd", *base_groups(model)),
        ("ftip",),
        columns=columns,
        allow_nonfinite=allow_nonfinite,
        ignore_extra=ignore_extra,
        options=options,
    )
    n = model.n
    total = 0
    try:
        tip = "ftip" in table.names or ftip is not None
        joint = (
            list(model.joint_names) if options.names == "joints" else [str(i + 1) for i in range(n)]
        )
        tip_names = ([f"tau_tip_{c}" for c in BASE_OUTPUT] if model.floating else []) + [
            f"tau_tip{'_' if options.names == 'joints' else ''}{joint[i]}" for i in range(n)
        ]
        names = reg.regressor_names(model, friction)
        if not model.coordinates.trivial:
            names, tip_names = _coordinate_regressor_names(model, friction, options.names)
        elif options.names == "joints":
            per_row = len(reg.parameter_names(model, friction))
            off = 6 * per_row if model.floating else 0
            names = names[:off] + [
                f"Y{joint[k // per_row]}_{c.split('_', 1)[1]}" for k, c in enumerate(names[off:])
            ]
        header = ([table.time_name] if table.time_name else []) + names + (tip_names if tip else [])
        with OutputSet() as out:
            writer = out.add(TableWriter(dest, header, precision))
            for rows in table:
                f = ftip_for(rows, ftip)
                base = base_for(table, rows)
                for s in _blocks(rows["q"].shape[0]):
                    b = (
                        None
                        if base is None
                        else BaseState(base.pose[s], base.twist[s], base.dtwist[s])
                    )
                    fs = None if f is None else (f if f.ndim == 1 else f[s])
                    Y, tau0 = reg.regressor(
                        model,
                        rows["q"][s],
                        rows["qd"][s],
                        rows["qdd"][s],
                        fs,
                        friction=friction,
                        offset=True,
                        base=b,
                        threads=threads,
                    )
                    block = Y.reshape(Y.shape[0], -1)
                    if tip:
                        block = np.concatenate([block, tau0], axis=1)
                    t = None if rows.t_out is None else rows.t_out[s]
                    writer.write(([] if t is None else [t]) + list(block.T))
                    total += block.shape[0]
    finally:
        table.close()
    return total


def _coordinate_regressor_names(model: Model, friction, names: str) -> tuple[list, list]:
    """(the regressor's columns, the tip torques') of mimic or ball coordinates: a row per
    velocity coordinate, ``{i}`` (``names`` "joints": the joint's name) for a scalar joint,
    ``{name}_mx`` .. ``{name}_mz`` for a ball; a floating base's ``base_mx`` .. first."""
    from ..io.columns import BALL_COMPONENTS, BASE_OUTPUT, user_joints

    rows, tips = [], []
    for i, (name, _, kind, _) in enumerate(user_joints(model), 1):
        if kind == "ball":
            rows += [f"{name}_{c}" for c in BALL_COMPONENTS["tau"]]
            tips += [f"_{name}_{c}" for c in BALL_COMPONENTS["tau"]]
        else:
            rows.append(name if names == "joints" else str(i))
            tips.append(f"_{name}" if names == "joints" else str(i))
    base = list(BASE_OUTPUT) if model.floating else []
    parameters = reg.parameter_names(model, friction)
    return (
        [f"Y{r}_{p}" for r in base + rows for p in parameters],
        [f"tau_tip_{c}" for c in base] + [f"tau_tip{t}" for t in tips],
    )


def parameters_table(
    model: Model, dest="-", *, friction: bool = False, precision: int | None = None
) -> np.ndarray:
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


def _subtrees(model: Model) -> np.ndarray:
    """(n, n) bool: [i, k] when link k is in the subtree of joint i."""
    n = model.n
    inside = np.zeros((n, n), dtype=bool)
    for k in range(n):
        i = k
        while i >= 0:
            inside[i, k] = True
            i = int(model.parent[i])
    return inside


def joint_support(model: Model, p: int) -> list:
    """Per joint i, the indices of pi (p,) that can move its torque (int arrays): the ten
    of every link in the subtree of i, and every joint term of joint i (named ``{i+1}_...``
    after the 10 n inertial ones, the same terms on every joint: else
    :func:`coordinate_support`). The rest of row i of Y is zero."""
    n = model.n
    inside = _subtrees(model)
    per_joint = (p - 10 * n) // n if n else 0
    out = []
    for i in range(n):
        cols = [10 * k + c for k in np.flatnonzero(inside[i]) for c in range(10)]
        cols += [10 * n + per_joint * i + c for c in range(per_joint)]
        out.append(np.array(cols, dtype=int))
    return out


def real_links(model: Model) -> np.ndarray:
    """The kernel indices of the links that carry parameters, in pi's order: every link
    but the massless virtual ones of a ball joint (all n for trivial coordinates)."""
    virtual = getattr(model, "virtual", None)
    if virtual is None:
        return np.arange(model.n)
    return np.flatnonzero(~np.asarray(virtual, dtype=bool))


def coordinate_friction(model: Model, friction):
    """``friction`` for mimic or ball joints: the joint terms of the independent scalar
    joints only (the measured effort is the master's; a mimic's own terms, and a ball's,
    stay the model's, known), as a {kernel joint name: terms} selection; ``friction`` as
    it is for trivial coordinates."""
    if model.coordinates.trivial or friction is None or friction is False:
        return friction
    from ..io.columns import user_joints

    per = reg.friction_terms(model, friction)
    own = {k for _, _, kind, k in user_joints(model) if kind != "ball"}
    return {model.joint_names[k]: per[k] if k in own else () for k in range(model.n)}


def coordinate_support(model: Model, names) -> list:
    """:func:`joint_support` by the parameters' names, for any joint terms (a selection
    that differs between joints) and for mimic or ball joints: per force row a of the
    coordinates (nv; the joints for trivial coordinates), the indices of pi (named
    ``names``, :func:`rnea.parameter_names`) that can move it: the ten of every link in
    the subtree of a kernel joint k that row a drives (P[k, a] != 0), and the joint terms
    of those k."""
    from ..kernel.regressor import INERTIAL_NAMES

    inside = _subtrees(model)
    owner = [(int(x.split("_", 1)[0]) - 1, x.split("_", 1)[1] in INERTIAL_NAMES) for x in names]
    out = []
    for a in range(model.coordinates.nv):
        driven = np.flatnonzero(model.coordinates.P[:, a])
        links = inside[driven].any(axis=0)
        cols = [
            c for c, (k, inertial) in enumerate(owner) if (links[k] if inertial else k in driven)
        ]
        out.append(np.array(cols, dtype=int))
    return out


class Accumulator:
    """The least-squares problem tau = Y pi over every row seen, in flat memory.

    Per joint i, the triangular factor R_i of [Y_i | tau_i] over the columns that can move
    joint i's torque (``support``, :func:`joint_support`; all when None): the residual of
    any pi on joint i is then ||R_i [pi_i; -1]|| exactly, and stacking the R_i gives the
    factor of the whole problem (:attr:`R`, (p + 1, p + 1)) for the cost of one QR of the
    stacked rows. Also per joint: the sums of tau (the fitted one) and of the measured
    torque and its square (for the mean and the R^2), and of Y's columns (the bias)."""

    def __init__(self, n: int, p: int, support=None):
        self.n, self.p = n, p
        self.support = (
            [np.arange(p)] * n if support is None else [np.asarray(s, dtype=int) for s in support]
        )
        self.Ri = [np.zeros((s.size + 1, s.size + 1)) for s in self.support]
        self.ts = np.zeros(n)  # sum of tau (as fitted)
        self.tt = np.zeros(n)  # sum of tau^2 (as fitted)
        self.ms = np.zeros(n)  # sum of the measured torque
        self.mm = np.zeros(n)  # sum of its square
        self.Ys = np.zeros((n, p))  # column sums of Y_i
        self.rows = 0
        self.weights = None  # (n,) per joint: its rows times this in R (None: all 1)
        self._R = None

    def add(self, Y: np.ndarray, tau: np.ndarray, measured: np.ndarray | None = None):
        """Y (N, n, p), tau (N, n); ``measured`` (N, n): the torques as logged when ``tau``
        is them less known terms (default: tau)."""
        N = Y.shape[0]
        if not N:
            return
        measured = tau if measured is None else measured
        for i, cols in enumerate(self.support):
            block = np.empty((N, cols.size + 1))
            block[:, :-1] = Y[:, i, cols]
            block[:, -1] = tau[:, i]
            k = cols.size + 1
            self.Ri[i] = np.linalg.qr(np.vstack([self.Ri[i], block]), mode="r")[:k]
            self.Ys[i, cols] += block[:, :-1].sum(axis=0)
        self.ts += tau.sum(axis=0)
        self.tt += (tau**2).sum(axis=0)
        self.ms += measured.sum(axis=0)
        self.mm += (measured**2).sum(axis=0)
        self.rows += N
        self._R = None

    def weigh(self, weights):
        """Weight joint i's rows by ``weights[i]`` in :attr:`R` (and :meth:`weighted_sse`,
        :attr:`weighted_total`) from now on; None: unweighted. The per-joint sums
        (:meth:`sse`, :meth:`metrics`) stay unweighted."""
        self.weights = None if weights is None else np.asarray(weights, dtype=np.float64)
        self._R = None

    @property
    def _w(self) -> np.ndarray:
        return np.ones(self.n) if self.weights is None else self.weights

    @property
    def R(self) -> np.ndarray:
        """The triangular factor (p + 1, p + 1) of W [Y | tau], rows stacked over joints
        (W the joint weights, :meth:`weigh`; 1 by default): R^T R = [Y | tau]^T W^2 [Y | tau]."""
        if self._R is None:
            p = self.p
            stack = np.zeros((sum(R.shape[0] for R in self.Ri), p + 1))
            r = 0
            for R, cols, w in zip(self.Ri, self.support, self._w):
                k = R.shape[0]
                stack[r : r + k, cols] = w * R[:, :-1]
                stack[r : r + k, p] = w * R[:, -1]
                r += k
            self._R = (
                np.linalg.qr(stack, mode="r")[: p + 1]
                if stack.shape[0] >= p + 1
                else np.vstack([stack, np.zeros((p + 1 - stack.shape[0], p + 1))])
            )
        return self._R

    def sse(self, pi: np.ndarray) -> np.ndarray:
        """Per joint (n,), the sum over rows of (tau - Y pi)^2."""
        out = np.empty(self.n)
        for i, (R, cols) in enumerate(zip(self.Ri, self.support)):
            out[i] = np.sum((R[:, :-1] @ pi[cols] - R[:, -1]) ** 2)
        return out

    def weighted_sse(self, pi: np.ndarray) -> np.ndarray:
        """Per joint (n,), the sum over rows of (w_i (tau - Y pi))^2."""
        return self._w**2 * self.sse(pi)

    @property
    def weighted_total(self) -> float:
        """The weighted torques' sum of squares, sum_i w_i^2 sum tau_i^2."""
        return float((self._w**2 * self.tt).sum())

    def metrics(self, pi: np.ndarray):
        """The agreement of Y pi (+ the known terms) with the measured torques, per joint
        (:class:`rnea.jobs.validate.TorqueMetrics`; ``max`` is not kept: NaN)."""
        from .validate import TorqueMetrics

        N = self.rows
        nan = np.full(self.n, np.nan)
        if N == 0:
            return TorqueMetrics(0, nan, nan, nan, nan, nan, nan)
        sse = self.sse(pi)
        rms = np.sqrt(sse / N)
        mrms = np.sqrt(self.mm / N)
        ss_tot = np.maximum(self.mm - self.ms**2 / N, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            r2 = np.where(ss_tot > 0, 1.0 - sse / ss_tot, np.nan)
            nrms = np.where(mrms > 0, rms / mrms, np.nan)
        bias = (self.ts - self.Ys @ pi) / N
        return TorqueMetrics(N, rms, nan, bias, r2, nrms, mrms)


@dataclass
class Identification:
    """The result of :func:`identify` (and of :func:`solve`, the plain least squares).

    parameters (p,)   the identified pi (the prior's value in unexcited directions)
    prior (p,)        pi_0, the input robot's
    names             the names of pi's entries ({j}_{p})
    rank              r, the number of identifiable combinations
    condition         largest over r-th singular value of the column-scaled regressor
    base              (r,) indices of the base parameters (column-pivoted QR order)
    combinations      per base parameter k, [(coefficient, index)], beta_k = sum of them
                      (the base parameter itself first, coefficient 1)
    base_values (r,)  the identified beta_k (of ``parameters``)
    base_std (r,)     their standard errors, from the plain fit's residual (of the problem
                      weighted by joint, ``weights``; independent noise)
    unidentifiable    the indices of the free parameters outside the base set
    residual_rms (n,) per joint, RMS of tau_meas - (Y pi + known terms), N m or N
    torque_rms (n,)   per joint, RMS of the measured torque (less the known terms)
    rows              rows used in the fit
    method            "consistent" or "ols"
    free              indices of the parameters fitted (the others are the prior's)
    ols (p,)          the plain least-squares fit nearest the prior (minimum norm)
    consistent (L,)   per link, whether its pseudo-inertia is positive semi-definite
    held_out          {"what": text, "identified": TorqueMetrics, "prior": TorqueMetrics}
                      on the rows held out (``holdout``), or None
    validation        the same on the ``validate`` logs, or None
    prior_residual_rms (n,) the prior's residual RMS on the rows fitted
    report            the report's content (:func:`report_data`), a dict
    weights (n,)      the joint weights of the fit (``weights="joint"``: sigma_ref / sigma_i,
                      :func:`joint_weights`), or None (unweighted)
    joint_sigma (n,)  the per-joint residual RMS of the first, unweighted plain fit they
                      come from (N m or N), or None
    weights_note      why the fit is unweighted under ``weights="joint"``, or None
    warnings          (source, line) pairs: what the run chose (as
                      :class:`rnea.jobs.differentiate.Note`) and warns about (identify's)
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
    method: str = "ols"
    free: np.ndarray | None = None
    ols: np.ndarray | None = None
    consistent: np.ndarray | None = None
    held_out: dict | None = None
    validation: dict | None = None
    report: dict | None = None
    prior_residual_rms: np.ndarray | None = None
    weights: np.ndarray | None = None
    joint_sigma: np.ndarray | None = None
    weights_note: str | None = None
    warnings: list = field(default_factory=list)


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


def parameter_scales(prior: np.ndarray, n: int, friction=None) -> np.ndarray:
    """A typical size of each parameter, the weights of the minimum-norm fit (p,): per link
    its mass m, its inertia I = trace(I_o) / 3 and sqrt(m I) for the first moments (the
    prior's; a massless link takes the mean of the others, 1 if none); NaN for the joint
    terms after the 10 n inertial ones (:func:`solve` takes theirs from the data)."""
    links = prior[: 10 * n].reshape(n, 10)
    m = links[:, 0].copy()
    inertia = (links[:, 4] + links[:, 6] + links[:, 9]) / 3.0
    for x in (m, inertia):
        good = x > 0
        x[~good] = x[good].mean() if good.any() else 1.0
    mc = np.sqrt(m * inertia)
    s = np.column_stack([m, mc, mc, mc] + [inertia] * 6).ravel()
    return np.concatenate([s, np.full(len(prior) - 10 * n, np.nan)])


def _reduced(R: np.ndarray, free: np.ndarray, pi_fixed: np.ndarray) -> np.ndarray:
    """The triangular factor (k + 1, k + 1) of the problem in the ``free`` columns of the
    factor R (p + 1, p + 1) of [Y | tau], the others held at ``pi_fixed`` (p,)."""
    p = R.shape[0] - 1
    fixed = np.setdiff1d(np.arange(p), free)
    rhs = R[:, p] - R[:, fixed] @ pi_fixed[fixed]
    return np.linalg.qr(np.column_stack([R[:, free], rhs]), mode="r")[: free.size + 1]


def _fill_scales(s, total, D):
    s = np.array(s, dtype=np.float64)
    D = np.where(D > 0, D, D.max() if D.size and D.max() > 0 else 1.0)
    data_scale = np.sqrt(total) / D
    s[~(s > 0)] = data_scale[~(s > 0)]
    return s


def solve(
    acc: Accumulator,
    prior: np.ndarray,
    names,
    rcond: float = DEFAULT_RCOND,
    source=None,
    scales=None,
    free=None,
) -> Identification:
    """The minimum-norm least-squares fit around ``prior`` of the problem in ``acc`` (see
    the module docstring); ``scales`` (p,) the typical size of each parameter (NaN: from
    the data, the value that alone would explain the RMS torque), the weights of the norm;
    ``free`` the indices fitted (default all; the others stay at the prior's)."""
    p = acc.p
    prior = np.asarray(prior, dtype=np.float64)
    if acc.rows == 0:
        raise TrajectoryError("no data rows to identify from", source)
    free = np.arange(p) if free is None else np.asarray(free, dtype=int)
    Rfull = acc.R
    if not np.isfinite(Rfull).all():
        raise TrajectoryError("the regressor or the torques are not finite", source)
    Rk = _reduced(Rfull, free, prior)
    k = free.size
    R, z = Rk[:k, :k], Rk[:k, k]
    D = np.sqrt((R**2).sum(axis=0))
    # A column of round-off alone (a parameter that moves no torque) is no direction.
    D[1e-13 * D.max() >= D] = 1.0 if D.max() == 0 else D.max()
    Rs = R / D
    _U, S, Vt = np.linalg.svd(Rs)
    r = int((rcond * S[0] < S).sum()) if S[0] > 0 else 0
    if r == 0:
        raise TrajectoryError("the trajectory excites no parameter (the regressor is zero)", source)
    p0 = prior[free]
    rhs = z - R @ p0
    s = np.full(k, np.nan) if scales is None else np.asarray(scales, dtype=np.float64)[free]
    s = _fill_scales(s, acc.weighted_total, D)
    # The least-squares solution nearest the prior in the metric of typical sizes:
    # delta = s y, y the minimum-norm solution of (R diag(s)) y = rhs on the r directions.
    Uw, Sw, Vtw = np.linalg.svd(R * s)
    delta = s * (Vtw[:r].T @ ((Uw[:, :r].T @ rhs) / Sw[:r]))
    pi = prior.copy()
    pi[free] = p0 + delta
    perm, T = _pivoted_qr_order(Rs)
    base, dep = perm[:r], perm[r:]
    K = np.linalg.solve(T[:r, :r], T[:r, r:]) if dep.size else np.zeros((r, 0))
    combinations = []
    for b in range(r):
        terms_k = [(1.0, int(free[base[b]]))]
        for d in range(dep.size):
            # Scaled coefficients below 1e-9 are round-off, not a dependence.
            if abs(K[b, d]) > 1e-9:
                terms_k.append((float(K[b, d] * D[dep[d]] / D[base[b]]), int(free[dep[d]])))
        combinations.append(terms_k)
    N = acc.rows
    res = acc.sse(pi)
    # Standard errors: Var(c^T pi) = sigma^2 c^T (Y^T W^2 Y)^+ c for c in Y's row space,
    # sigma^2 the residual variance of the N n stacked weighted equations (the noise of
    # joint i about sigma / w_i: alike on every joint when unweighted).
    dof = N * acc.n - r
    sigma2 = acc.weighted_sse(pi).sum() / dof if dof > 0 else np.nan
    C = np.zeros((r, k))
    where = {int(i): a for a, i in enumerate(free)}
    for b, combo in enumerate(combinations):
        for c, i in combo:
            C[b, where[i]] = c
    std = np.sqrt(sigma2) * np.linalg.norm((Vt[:r] @ (C / D).T) / S[:r, None], axis=0)
    return Identification(
        pi,
        prior,
        list(names),
        r,
        float(S[0] / S[r - 1]),
        free[base],
        combinations,
        combination_values(combinations, pi),
        std,
        np.sort(free[dep]),
        np.sqrt(res / N),
        np.sqrt(acc.tt / N),
        N,
        "ols",
        free,
        pi.copy(),
    )


#: The arguments the report's advice and method lines may name (in backquotes).
REPORT_PARAMS = (
    "method",
    "rcond",
    "prior_weight",
    "effort_scale",
    "only",
    "friction",
    "derive_window",
    "weights",
)
#: The modes of ``weights``.
WEIGHTS = ("joint", "none")
#: A joint's weight is at most this many times the least-weighted joint's (a joint the
#: model fits to round-off would otherwise turn into a constraint on the others).
MAX_WEIGHT_RATIO = 1e3


def joint_weights(acc: Accumulator, pi: np.ndarray, rank: int):
    """Weighted least squares by joint (Gautier's WLS): from the residual of a first plain
    fit ``pi`` (p,), each joint's noise sigma_i = RMS(tau_i - Y_i pi), and the weight w_i =
    sigma_ref / sigma_i (sigma_ref the RMS of the sigma_i, so equal noise gives w = 1 and
    the weighted cost is the unweighted one's size; sigma_i floored at
    1 / ``MAX_WEIGHT_RATIO`` of the largest). Returns (weights (n,) or None, sigma (n,),
    note): None with a note when the residual cannot tell the joints' noise apart (fewer
    residual degrees of freedom than parameters, or a residual at round-off)."""
    N, n = acc.rows, acc.n
    sigma = np.sqrt(acc.sse(pi) / N) if N else np.zeros(n)
    if N * n - rank < rank:
        return (
            None,
            sigma,
            (f"{N} rows are too few to tell each joint's noise from its residual: unweighted"),
        )
    scale = np.sqrt(acc.tt.sum() / (N * n))
    if not sigma.max() > 1e-9 * scale:
        return None, sigma, "the first fit leaves no residual (noise-free torques): unweighted"
    s = np.maximum(sigma, sigma.max() / MAX_WEIGHT_RATIO)
    return np.sqrt((s**2).mean()) / s, sigma, None


def combination_values(combinations, pi) -> np.ndarray:
    """beta_k = sum c pi_i over each combination's (c, i)."""
    return np.array([sum(c * pi[i] for c, i in combo) for combo in combinations])


def consistency(model: Model, pi: np.ndarray) -> list:
    """Per link, the smallest and largest eigenvalue of its pseudo-inertia (>= 0:
    physically consistent): [(link index, eigmin, eigmax)]."""
    out = []
    for a, j in enumerate(real_links(model)):
        e = np.linalg.eigvalsh(reg.pseudo_inertia(pi[10 * a : 10 * a + 10]))
        out.append((int(j), float(e[0]), float(e[-1])))
    return out


def is_consistent(lo: float, hi: float) -> bool:
    """A pseudo-inertia with eigenvalues lo .. hi is positive semi-definite (to round-off)."""
    return lo >= -1e-12 * max(abs(hi), 1e-300)


def term_bounds(names, n: int, free) -> list:
    """[(index, lower bound or None)] of the joint terms among ``free``: by the term's name
    (``{i}_{term}``), 0 for :data:`rnea.jobs.consistent.NONNEGATIVE_TERMS`, None (free:
    ``offset``) otherwise."""
    from .consistent import NONNEGATIVE_TERMS

    out = []
    for i in free:
        if i >= 10 * n:
            term = names[i].split("_", 1)[1]
            out.append((int(i), 0.0 if term in NONNEGATIVE_TERMS else None))
    return out


def _combination_text(names, combo) -> str:
    parts = []
    for c, i in combo:
        if not parts:
            parts.append(names[i])
        else:
            parts.append(f"{'-' if c < 0 else '+'} {abs(c):.6g}*{names[i]}")
    return " ".join(parts)


def _num(x):
    x = float(x)
    return x if np.isfinite(x) else None


def report_data(
    model: Model,
    result: Identification,
    sources,
    friction,
    prefix: str,
    prior_weight=None,
    failure=None,
    warnings=(),
    fit_info=None,
) -> dict:
    """The identification report's content, JSON-ready (what every format shows): the
    robot, logs and rows, the method, rank and condition number, the base parameters with
    their standard errors, the parameters not identified, per joint the residual (and the
    held-out and validation figures beside the prior's), each link's consistency (prior and
    identified), the status and the advice that fits it."""
    from .validate import force_rows

    names = result.names
    joints, unit = force_rows(model)
    real = real_links(model)
    links = []
    for (j, lo, hi), (_, plo, phi) in zip(
        consistency(model, result.parameters), consistency(model, result.prior)
    ):
        links.append(
            {
                "link": j + 1,
                "name": model.link_names[j],
                "consistent": is_consistent(lo, hi),
                "eigenvalues": [_num(lo), _num(hi)],
                "prior_consistent": is_consistent(plo, phi),
            }
        )
    free = set(range(len(names))) if result.free is None else {int(i) for i in result.free}
    d = {
        "robot": model.name,
        "joints": joints,
        "units": unit,
        "logs": [str(s) for s in sources],
        "rows": int(result.rows),
        "torques": _torque_text(model, prefix),
        "method": result.method,
        "prior_weight": None if result.method == "ols" else prior_weight,
        "parameters_count": len(names),
        "fitted": sorted(names[i] for i in free),
        "rank": int(result.rank),
        "condition": _num(result.condition),
        "residual_rms": [_num(x) for x in result.residual_rms],
        "torque_rms": [_num(x) for x in result.torque_rms],
        "base": [
            {
                "combination": _combination_text(names, c),
                "value": _num(v),
                "std": _num(e),
                "alone": len(c) == 1,
            }
            for c, v, e in zip(result.combinations, result.base_values, result.base_std)
        ],
        "not_identified": [names[i] for i in result.unidentifiable],
        "links": links,
        "parameters": {names[i]: _num(result.parameters[i]) for i in range(len(names))},
        "prior": {names[i]: _num(result.prior[i]) for i in range(len(names))},
        "status": "failed" if failure else "ok",
        "failure": failure,
        "warnings": list(warnings),
        "fit": fit_info or {},
    }
    for key, what in (("held_out", result.held_out), ("validation", result.validation)):
        d[key] = (
            None
            if what is None
            else {
                "what": what["what"],
                "identified": what["identified"].as_dict(joints),
                "prior": what["prior"].as_dict(joints),
            }
        )
    d["prior_residual_rms"] = (
        None if result.prior_residual_rms is None else [_num(x) for x in result.prior_residual_rms]
    )
    d["weights"] = {
        "mode": "none" if result.joint_sigma is None else "joint",
        "sigma": None if result.joint_sigma is None else [_num(x) for x in result.joint_sigma],
        "weights": None if result.weights is None else [_num(x) for x in result.weights],
        "note": result.weights_note,
    }
    shifts = (
        com_shifts(model, result.parameters)
        if np.isfinite(result.parameters).all()
        else [None] * len(real)
    )
    d["frames"] = {
        "moved": {
            model.link_names[real[a]]: [_num(x) for x in c]
            for a, c in enumerate(shifts)
            if c is not None
        },
        "kept": [
            model.link_names[real[a]] for a in massless_links(model, result.parameters, shifts)
        ],
    }
    if not model.coordinates.trivial:  # the joints, beside the force rows of "joints"
        d["joint_count"] = _joint_count(model)
    d["advice"] = advice(d, friction)
    return d


def _torque_text(model: Model, prefix: str) -> str:
    """The measured columns, as the report names them: PREFIX1..PREFIXn, or each of them
    for mimic or ball joints (:func:`rnea.io.columns.output_columns`)."""
    if model.coordinates.trivial:
        return f"{prefix}1..{prefix}{model.n}"
    from ..io.columns import output_columns

    return ", ".join(output_columns(model, prefix))


def advice(d: dict, friction) -> list:
    """What to try, for what the report shows went wrong or is weak."""
    out = []
    bad = [f"link {x['link']} ({x['name']})" for x in d["links"] if not x["consistent"]]
    if bad:
        out.append(
            f"{', '.join(bad)} not physically consistent: the plain least-squares fit "
            "(`method` ols) follows the noise where the log excites little; drop "
            "`method` ols (the default fit keeps every link a real body), or excite "
            "the robot more, or raise `rcond`"
        )
    prior_bad = [f"link {x['link']}" for x in d["links"] if not x["prior_consistent"]]
    if prior_bad:
        out.append(
            f"the prior robot's {', '.join(prior_bad)} is not a physical body: its "
            "unidentified directions were moved to the nearest consistent body; check "
            "the robot file"
        )
    if d.get("failure") and d["prior_weight"] == 0:
        out.append(
            "`prior_weight` 0 leaves the directions the log does not excite free (a "
            "link's mass may go to zero, its centre of mass anywhere): give a weight "
            "> 0 (the default 1e-10 keeps them at the prior's)"
        )
    cond = d["condition"]
    if cond is not None and cond > 1e4:
        out.append(
            f"condition number {cond:.3g}: the log excites some combinations poorly "
            "(large standard errors); a richer trajectory (more joints moving, faster, "
            "over more of the workspace) identifies more"
        )
    for key, label in (("held_out", "held-out rows"), ("validation", "validation logs")):
        h = d.get(key)
        if not h:
            continue
        ident = [j["rms"] for j in h["identified"]["joints"]]
        prior = [j["rms"] for j in h["prior"]["joints"]]
        worse = [
            d["joints"][i]
            for i in range(len(ident))
            if ident[i] is not None and prior[i] is not None and ident[i] > prior[i]
        ]
        if worse:
            out.append(
                f"on the {label} the identified robot predicts {', '.join(worse)} worse "
                "than the prior: the fit follows what this log alone shows; raise "
                "`prior_weight`, or fit on more varied logs"
            )
    big = [
        d["joints"][i]
        for i, (r, t) in enumerate(zip(d["residual_rms"], d["torque_rms"]))
        if r is not None and t and r > 0.2 * t
    ]
    if big:
        hint = (
            "the effort scale (currents, not torques: `effort_scale` or the robot's "
            "transmission), or a load at the tip (`only`)"
        )
        if not friction:
            hint = "friction (`friction`), " + hint
        out.append(
            f"residual above 20 % of the torque on {', '.join(big)}: the model misses "
            f"something ({hint}), or the derivatives are noisy (`derive_window`)"
        )
    return out


def report_text(
    model: Model, result: Identification, source, friction, prefix: str, data: dict | None = None
) -> str:
    """The identification report as plain text (what ``rnea identify`` writes to stderr,
    and to a ``report`` file that is not .md, .json or .html)."""
    d = data if data is not None else report_data(model, result, [source], friction, prefix)
    names = result.names
    n = len(d["joints"])
    rows = f"{result.rows} rows"
    lines = [
        f"rnea identify: {model.name} ({_joint_count(model)}) from {', '.join(d['logs'])}: "
        f"{rows}, torques {d['torques']}, {len(names)} parameters "
        f"({_term_text(names, len(real_links(model)))}); fitted {len(d['fitted'])}",
        f"method: {_method_text(d)}",
        f"identifiable combinations: {result.rank} of {len(d['fitted'])}; condition "
        f"number (column-scaled regressor, identifiable part): {result.condition:.6g}",
    ]
    unit = d["units"]
    lines.append(
        "residual RMS per joint: "
        + ", ".join(
            f"{d['joints'][i]} {result.residual_rms[i]:.4g} {unit[i]} "
            f"({100 * result.residual_rms[i] / result.torque_rms[i]:.3g} %)"
            if result.torque_rms[i] > 0
            else f"{d['joints'][i]} {result.residual_rms[i]:.4g}"
            for i in range(n)
        )
    )
    un = d["not_identified"]
    lines.append(
        f"not identifiable from this trajectory ({len(un)}; the prior's values in "
        f"the unexcited directions): {', '.join(un) if un else 'none'}"
    )
    alone = [b for b in d["base"] if b["alone"]]
    lines.append(f"identifiable alone ({len(alone)}; value +- standard error):")
    lines += [f"  {b['combination']} = {_f(b['value'], 6)} +- {_f(b['std'], 2)}" for b in alone]
    mixed = [b for b in d["base"] if not b["alone"]]
    lines.append(f"identifiable only in combination ({len(mixed)}):")
    lines += [f"  {b['combination']} = {_f(b['value'], 6)} +- {_f(b['std'], 2)}" for b in mixed]
    lines.append("physical consistency (pseudo-inertia 4x4 positive semi-definite):")
    for x in d["links"]:
        lo, hi = x["eigenvalues"]
        lines.append(
            f"  link {x['link']} ({x['name']}): "
            f"{'consistent' if x['consistent'] else 'NOT physically consistent'} "
            f"(pseudo-inertia eigenvalues {_f(lo)} .. {_f(hi)})"
            + ("" if x["prior_consistent"] else "; the prior's is not")
        )
    for key in ("held_out", "validation"):
        h = d.get(key)
        if h:
            lines.append(
                f"{h['what']}: per joint RMS (N m or N), R^2, normalised RMS, identified | prior:"
            )
            for a, b in zip(h["identified"]["joints"], h["prior"]["joints"]):
                lines.append(
                    f"  {a['joint']}: {_f(a['rms'])} {_f(a['r2'])} {_f(a['nrms'])} | "
                    f"{_f(b['rms'])} {_f(b['r2'])} {_f(b['nrms'])}"
                )
    lines.append(weights_text(d))
    if not d["failure"]:
        lines.append(frames_text(d))
    if d["failure"]:
        lines.append(f"FAILED: {d['failure']}")
    lines += [f"advice: {a}" for a in d["advice"]]
    lines += [f"warning: {w}" for w in d["warnings"]]
    return "\n".join(lines) + "\n"


def weights_text(d: dict) -> str:
    """The report's line on the joint weights."""
    w = d.get("weights") or {}
    if w.get("mode") != "joint":
        return "weights: none (every joint's rows alike, `weights` none)"
    if w.get("weights") is None:
        return f"weights: none ({w.get('note')})"
    return (
        "weights by joint (`weights` joint: 1 over the joint's residual RMS in a first "
        "plain fit, relative): "
        + ", ".join(
            f"{j} {_f(x, 3)} (residual {_f(r, 3)})"
            for j, x, r in zip(d["joints"], w["weights"], w["sigma"])
        )
    )


def frames_text(d: dict) -> str:
    """The report's line on the written robot's frames."""
    f = d.get("frames") or {}
    kept = f.get("kept") or []
    text = (
        "frames: the parameters here are in the prior's link frames; the written robot's "
        "link frames are moved to the identified centres of mass (a translation, axes "
        "kept)"
    )
    if kept:
        text += f"; {', '.join(kept)} (identified mass about zero) keep the prior's frame"
    return text


def _joint_count(model: Model) -> str:
    """``7 joints``; with mimic joints also the independent ones, with ball joints the
    velocity coordinates."""
    if model.coordinates.trivial:
        return f"{model.n} joints"
    from ..io.columns import user_joints

    c = model.coordinates
    own = len(user_joints(model))
    if c.mimics:
        return f"{own + len(c.mimics)} joints, {own} independent"
    return f"{own} joints, {c.nv} velocity coordinates"


def _f(x, digits=4):
    return "-" if x is None else f"{x:.{digits}g}"


def _term_text(names, n):
    terms = list(dict.fromkeys(x.split("_", 1)[1] for x in names[10 * n :]))
    return "10 per link" + (f", {', '.join(terms)} per joint" if terms else "")


def _method_text(d):
    if d["method"] == "ols":
        return "plain least squares, nearest the prior (`method` ols)"
    return (
        f"physically consistent least squares (every pseudo-inertia positive "
        f"semi-definite), prior weight {d['prior_weight']:g}"
    )


def report_sections(d: dict) -> list:
    """The report as :class:`rnea.io.report.Section` s (for HTML and Markdown)."""
    from ..io.report import Section, Table

    joints = d.get("joint_count") or f"{len(d['joints'])} joints"
    summary = [
        f"Robot {d['robot']}, {joints}; logs {', '.join(d['logs'])}: "
        f"{d['rows']} rows, torques {d['torques']}.",
        f"Method: {_method_text(d)}.",
        f"Identifiable combinations: {d['rank']} of {len(d['fitted'])} fitted "
        f"({d['parameters_count']} parameters); condition number "
        f"{cell(d['condition'])}.",
        weights_text(d)[0].upper() + weights_text(d)[1:] + ".",
    ]
    if not d["failure"]:
        summary.append(frames_text(d)[0].upper() + frames_text(d)[1:] + ".")
    if d["failure"]:
        summary.insert(0, f"FAILED: {d['failure']}")
    out = [Section("Summary", summary)]
    out.append(
        Section(
            "Residual per joint",
            [
                Table(
                    ["joint", "residual RMS", "torque RMS", "unit"],
                    [
                        [j, r, t, u]
                        for j, r, t, u in zip(
                            d["joints"], _nan(d["residual_rms"]), _nan(d["torque_rms"]), d["units"]
                        )
                    ],
                )
            ],
        )
    )
    for key, title in (("held_out", "Held-out rows"), ("validation", "Validation logs")):
        h = d.get(key)
        if h:
            rows = [
                [a["joint"], *_nan([a["rms"], a["r2"], a["nrms"], b["rms"], b["r2"], b["nrms"]])]
                for a, b in zip(h["identified"]["joints"], h["prior"]["joints"])
            ]
            out.append(
                Section(
                    title,
                    [
                        h["what"],
                        Table(
                            ["joint", "RMS", "R^2", "nRMS", "prior RMS", "prior R^2", "prior nRMS"],
                            rows,
                        ),
                    ],
                )
            )
    out.append(
        Section(
            "Physical consistency",
            [
                Table(
                    [
                        "link",
                        "name",
                        "consistent",
                        "pseudo-inertia eigmin",
                        "eigmax",
                        "prior consistent",
                    ],
                    [
                        [
                            x["link"],
                            x["name"],
                            x["consistent"],
                            x["eigenvalues"][0],
                            x["eigenvalues"][1],
                            x["prior_consistent"],
                        ]
                        for x in d["links"]
                    ],
                )
            ],
        )
    )
    out.append(
        Section(
            "Base parameters",
            [
                Table(
                    ["combination", "value", "standard error"],
                    [[b["combination"], *_nan([b["value"], b["std"]])] for b in d["base"]],
                    digits=6,
                )
            ],
        )
    )
    out.append(
        Section(
            "Not identified (the prior's values in the directions the logs do not excite)",
            [list(d["not_identified"]) or "none"],
        )
    )
    if d["advice"] or d["warnings"]:
        out.append(
            Section("Advice", [list(d["advice"]) + [f"warning: {w}" for w in d["warnings"]]])
        )
    out.append(
        Section(
            "Parameters",
            [
                Table(
                    ["parameter", "identified", "prior"],
                    [[k, *_nan([v, d["prior"][k]])] for k, v in d["parameters"].items()],
                    digits=6,
                )
            ],
        )
    )
    return out


def _nan(xs):
    return [np.nan if x is None else x for x in xs]


def cell(x):
    return "-" if x is None else f"{x:.4g}"


def render_report(path, model, result, data, friction, prefix) -> str:
    """The report in the format of ``path``'s suffix: .json, .md, .html, else text."""
    import json

    suffix = str(path).lower().rsplit(".", 1)[-1] if "." in str(path) else ""
    title = f"rnea identify: {data['robot']}"
    if suffix == "json":
        return json.dumps(data, indent=1) + "\n"
    if suffix in ("md", "markdown"):
        from ..io.report import markdown_report

        return markdown_report(title, report_sections(data))
    if suffix in ("html", "htm"):
        from ..io.report import html_report

        return html_report(title, report_sections(data))
    return report_text(
        model, result, data["logs"][0] if data["logs"] else "", friction, prefix, data
    )


#: A link whose identified mass is at most this share of the heaviest link's keeps its
#: frame in the written robot (its centre of mass is not defined to any precision).
MASSLESS_SHARE = 1e-9


def com_shifts(model: Model, pi: np.ndarray) -> list:
    """Per link j, the centre of mass c_j = h_j / m_j (3,) of the ten parameters ``pi[10 j:
    10 j + 10]`` in its frame {j} (m), where the written robot puts {j}'s origin; None where
    {j} stays: a mass of about zero (at most ``MASSLESS_SHARE`` of the heaviest link's, or
    a centre beyond the reach a robot file takes) or a centre already at the origin. With
    a ball joint's virtual links, j counts the links with parameters (:func:`real_links`);
    the child of a ball keeps its frame (the ball's centre is its origin)."""
    from ..io.columns import user_joints
    from ..model.model import MAX_REACH

    n = len(real_links(model))
    balls = {k for _, _, kind, k in user_joints(model) if kind == "ball"}
    masses = np.asarray(pi[: 10 * n : 10], dtype=np.float64)
    heaviest = masses.max() if n and masses.max() > 0 else 0.0
    out = []
    for j, k in enumerate(real_links(model)):
        m, h = float(pi[10 * j]), np.asarray(pi[10 * j + 1 : 10 * j + 4], dtype=np.float64)
        if not h.any() or k in balls:
            out.append(None)
            continue
        c = h / m if m > MASSLESS_SHARE * heaviest and m > 0 else None
        out.append(c if c is not None and np.linalg.norm(c) < MAX_REACH else None)
    return out


def massless_links(model: Model, pi: np.ndarray, shifts=None) -> list:
    """The indices of the links whose frame stays for want of a mass (:func:`com_shifts`)."""
    shifts = com_shifts(model, pi) if shifts is None else shifts
    return [j for j, c in enumerate(shifts) if c is None and np.any(pi[10 * j + 1 : 10 * j + 4])]


def written_parameters(model: Model, pi: np.ndarray, shifts=None) -> np.ndarray:
    """The parameters ``pi`` (p,) (in ``model``'s link frames) in the written robot's frames:
    each link's ten about its centre of mass (:func:`com_shifts`; h = 0 there), the joint
    terms as they are."""
    shifts = com_shifts(model, pi) if shifts is None else shifts
    out = np.array(pi, dtype=np.float64)
    for j, c in enumerate(shifts):
        if c is None:
            continue
        T = np.eye(4)
        T[:3, 3] = -c  # {j} seen from the new origin
        out[10 * j : 10 * j + 10] = reg.transform_parameters(pi[10 * j : 10 * j + 10], T)
        out[10 * j + 1 : 10 * j + 4] = 0.0  # h - m c, round-off
    return out


def identified_description(
    model: Model, pi: np.ndarray, friction, warnings: list, names=None
) -> dict:
    """The robot description of ``model`` with its parameters replaced by ``pi`` (p,, in
    ``model``'s link frames): each link's frame {j} translated to its identified centre of
    mass c_j (:func:`com_shifts`; axes kept, a link of about zero mass keeps its frame), so
    its home pose M_j becomes M_j T(c_j), its screw axis Ad_{T(-c_j)} A_j, its G the
    block-diagonal inertia about c_j, and the named frames on it T(-c_j) M; the base, the
    tip {n+1} and every pose in {0} stay. The joint terms after the ten per link by name
    (``{i}_{term}``; a negative value where the term cannot be, written as 0 with a line in
    ``warnings``). The torques are those of ``pi`` in ``model``'s frames."""
    from ..model import lie
    from .consistent import NONNEGATIVE_TERMS

    d = model.to_dict()
    real = real_links(model)
    n = len(real)
    at = {int(k): a for a, k in enumerate(real)}  # kernel link -> its link in d
    shifts = com_shifts(model, pi)
    moved = written_parameters(model, pi, shifts)
    for a, j in enumerate(real):
        G = reg.spatial_inertia(pi[10 * a : 10 * a + 10])
        low = np.linalg.eigvalsh(G).min()
        if low < -1e-9 * max(1.0, np.abs(G).max()):
            raise RneaError(
                f"the identified inertia of link {j + 1} ({model.link_names[j]}) "
                f"is not positive semi-definite (smallest eigenvalue {low:.3g}): no "
                "robot file can hold it; drop `method` ols, excite the robot more "
                "or raise `rcond`",
                params=("method", "rcond"),
            )
        link = d["links"][a]
        c = shifts[a]
        if c is not None:
            T = np.eye(4)
            T[:3, 3] = c
            link["M"] = (model.M[j] @ T).tolist()
            T[:3, 3] = -c
            link["A"] = (lie.adjoint(T) @ model.A[j]).tolist()
            G = reg.spatial_inertia(moved[10 * a : 10 * a + 10])
            for f in d.get("frames") or ():
                if f["parent"] == model.link_names[j]:
                    f["M"] = (T @ np.asarray(f["M"])).tolist()
        link["G"] = G.tolist()
    names = names if names is not None else reg.parameter_names(model, friction)
    for k in range(10 * n, len(pi)):
        joint, key = names[k].split("_", 1)
        link = d["links"][at[int(joint) - 1]]
        value = float(pi[k])
        if value < 0 and key in NONNEGATIVE_TERMS:
            warnings.append(f"{names[k]} identified as {value:.4g} < 0: written as 0")
            value = 0.0
        link.pop(key, None)
        if value:
            link[key] = value
    if len(pi) > 10 * n:
        for a, i in enumerate(real):
            link = d["links"][a]
            if (
                any(link.get(k) for k in ("coulomb", "coulomb_pos", "coulomb_neg"))
                and model.coulomb_velocity[i] != 0.01
            ):
                link["coulomb_velocity"] = float(model.coulomb_velocity[i])
    if d.get("description") is not None:
        d["description"] = (
            f"{d['description']} (parameters identified by rnea identify)"
            if d["description"]
            else "parameters identified by rnea identify"
        )
    return d


def identified_header(model: Model, sources, kept=()) -> str:
    """The comment that heads the identified robot's YAML: what it was fitted to, and its
    frames (each link's moved to its identified centre of mass; ``kept`` the indices of
    the links left where they were, :func:`massless_links`)."""
    import textwrap

    from ..model.yaml_writer import comment_text

    logs = ", ".join(str(s) for s in sources) or "-"
    stay = (
        f" (but {', '.join(model.link_names[real_links(model)[j]] for j in kept)}, of "
        "identified mass "
        "about zero, whose frame is the prior's)"
        if kept
        else ""
    )
    note = (
        f"Identified by rnea identify: the parameters of {model.name} fitted to {logs}. "
        f"Frames: {{0}} and {{n+1}} are {model.name}'s; each link's {{i}} has "
        f"{model.name}'s axes, its origin moved to the identified centre of mass{stay}, "
        "so each G (6x6, rotational block first) is block-diagonal: the rotational "
        "inertia about the centre of mass, and the mass."
    )
    return "".join(f"# {line}\n" for line in textwrap.wrap(comment_text(note), 88))


def _body(text: str) -> str:
    """YAML ``text`` without its leading comment lines."""
    lines = text.splitlines(keepends=True)
    k = 0
    while k < len(lines) and lines[k].startswith("#"):
        k += 1
    return "".join(lines[k:])


def parse_holdout(text) -> float:
    """``holdout``: "30%" or 0.3 -> 0.3, a share in (0, 1)."""
    s = str(text).strip()
    try:
        share = float(s[:-1]) / 100.0 if s.endswith("%") else float(s)
    except ValueError:
        share = np.nan
    if not 0.0 < share < 1.0:
        raise RneaError(
            f"`holdout`: expected a share of the rows such as 30% or 0.3 (in (0, 1)), got {text!r}",
            params=("holdout",),
        )
    return share


def _only_link(model: Model, only) -> int:
    """``only``'s link, the position of its ten in pi (0-based; the link index for trivial
    coordinates): a link name, a named frame's (the link it is fixed to: ``tool0``), its
    1-based number, or True/"*"/"" for the last link."""
    if only is True or only in ("*", "", "last", "tip"):
        return _real_position(model, model.n - 1, "last")
    text = str(only)
    if text in model.link_names:
        return _real_position(model, model.link_names.index(text), text)
    frame = next((f for f in model.frames if f.name == text and f.parent >= 0), None)
    if frame is not None:
        return _real_position(model, frame.parent, text)
    if text.isdigit() and 1 <= int(text) <= model.n:
        return _real_position(model, int(text) - 1, text)
    raise RneaError(
        f"`only`: no link {text!r} in {model.name} (its links: "
        f"{', '.join(model.link_names)}, or a frame on one; or a number 1..{model.n})",
        params=("only",),
    )


def _real_position(model: Model, k: int, text: str) -> int:
    """Link k's position among the links with parameters (:func:`real_links`), or a
    one-line error for a ball joint's massless virtual link."""
    real = [int(x) for x in real_links(model)]
    if k not in real:
        raise RneaError(
            f"`only`: {text!r} is a massless virtual link of a ball joint in {model.name} "
            "(it has no parameters); name the ball's child link",
            params=("only",),
        )
    return real.index(k)


def _independent_friction(model: Model, friction, sources, warnings: list):
    """:func:`coordinate_friction`, with a note on the joint terms held at the model's."""
    from ..io.columns import user_joints
    from .differentiate import Note

    chosen = reg.friction_terms(model, friction)
    kept = coordinate_friction(model, friction)
    own = {k for _, _, kind, k in user_joints(model) if kind != "ball"}
    held = [model.joint_names[k] for k in range(model.n) if chosen[k] and k not in own]
    if held:
        warnings.append(
            (
                ", ".join(map(str, sources)),
                Note(
                    "`friction`: the joint terms are identified per independent joint (the "
                    "measured effort is the master's); those of "
                    f"{', '.join(held)} (mimic or ball joints) stay the model's",
                    ("friction",),
                ),
            )
        )
    return kept


class _Reader:
    """Reads logs block by block into accumulators: Y of each block and the torques to fit
    (measured, times the effort scale, less the tip's share and the joint terms not
    identified)."""

    def __init__(
        self,
        model,
        tau,
        friction,
        ftip,
        columns,
        threads,
        ignore_extra,
        options,
        derive,
        warnings,
        scale=None,
    ):
        self.model, self.tau, self.friction, self.ftip = model, tau, friction, ftip
        self.columns, self.threads, self.ignore_extra = columns, threads, ignore_extra
        self.options, self.derive, self.warnings = options, derive, warnings
        self.scale = scale
        self.sources = []

    def table(self, source):
        from .validate import measured_torques

        return measured_torques(
            self.model, source, self.tau, self.columns, self.ignore_extra, self.options, self.derive
        )

    def count(self, source) -> int:
        """The rows of ``source`` that :meth:`read` would use (after the range options)."""
        table = self.table(source)
        try:
            return sum(rows["q"].shape[0] for rows in table)
        finally:
            table.close()

    def read(self, source, into, cut=None, rest=None):
        """Add ``source``'s rows to ``into``; with ``cut``, rows from index ``cut`` on go to
        ``rest`` instead."""
        from .torques import with_derivatives

        model = self.model
        table = self.table(source)
        said = []
        try:
            self.sources.append(table.source)
            known = model.has_joint_terms
            for rows in with_derivatives(table, self.derive, said):
                f = ftip_for(rows, self.ftip)
                N = rows["q"].shape[0]
                for s in (
                    slice(a, min(a + FIT_BLOCK_ROWS, N)) for a in range(0, N, FIT_BLOCK_ROWS)
                ):
                    q, qd, qdd = rows["q"][s], rows["qd"][s], rows["qdd"][s]
                    Y = reg.regressor(
                        model, q, qd, qdd, friction=self.friction, threads=self.threads
                    )
                    meas = rows[self.tau][s]
                    if self.scale is not None:
                        meas = meas * self.scale
                    t = meas.copy()
                    if f is not None:
                        t -= terms.tip_torques(
                            model, q, f if f.ndim == 1 else f[s], threads=self.threads
                        )
                    if known:
                        t -= reg.known_joint_torques(model, qd, qdd, self.friction)
                    if cut is None:
                        into.add(Y, t, meas)
                        continue
                    start = rows.start + s.start
                    k = int(np.clip(cut - start, 0, Y.shape[0]))
                    into.add(Y[:k], t[:k], meas[:k])
                    rest.add(Y[k:], t[k:], meas[k:])
        finally:
            table.close()
        self.warnings += [(table.source, w) for w in said]


@said_returned
@takes_options
def identify(
    model: Model,
    source,
    dest,
    *,
    tau: str = "tau_meas",
    friction=False,
    ftip=None,
    columns: ColumnMap | None = None,
    rcond: float = DEFAULT_RCOND,
    report=None,
    threads: int | None = None,
    ignore_extra: bool = False,
    options: TableOptions | None = None,
    method: str = "consistent",
    prior_weight: float | None = None,
    only=None,
    holdout=None,
    validate=(),
    derive=None,
    effort_scale=None,
    weights: str = "joint",
    warnings: list | None = None,
    words=None,
) -> Identification:
    """``rnea identify``: fit the parameters of ``model`` to the measured torques
    ``{tau}1..{tau}n`` of ``source`` (one log or a list of them, each with q, qd, qdd, or q
    and t with ``derive``; ftip columns or ``ftip`` if the robot pushes on its
    environment), write the identified robot as YAML to ``dest`` and the report to
    ``report`` (a path: .md, .json, .html by its suffix, else text; None for text on
    stderr).

    ``method``: "consistent" (default): every link a physical body, every armature and
    friction coefficient >= 0, at the least-squares cost plus ``prior_weight`` times the
    distance to the prior (:mod:`rnea.jobs.consistent`); "ols": the plain minimum-norm
    least squares (a link may come out inconsistent: the report says so; one whose spatial
    inertia is not positive semi-definite fails the run, after writing the report).
    Without ``friction``, the model's joint terms are taken as known and subtracted from
    the measurements; with it they are identified too. ``only``: a link (name, 1-based
    number, or True for the last) whose ten parameters alone are fitted, the rest held at
    the model's (a tool or payload). ``holdout``: a share (0.3 or "30%") of each log's
    rows, its last ones, held out of the fit and reported on; ``validate``: logs only
    reported on. ``derive`` (:class:`rnea.jobs.differentiate.Derivation`): qd and qdd from
    t and q. ``effort_scale``: the measured columns are efforts (motor currents), times
    this per joint are the torques (:func:`rnea.model.transmission.effort_scale`: "robot"
    for the robot's transmissions, n numbers or NAME=VALUE pairs; None: the robot's
    transmissions when it has any, said in a note, else the columns are joint torques).
    ``weights``: "joint" (default): weighted least squares by joint, each joint's rows
    weighted by 1 / its residual RMS in a first plain fit (:func:`joint_weights`; from the
    factors already kept, no second pass over the logs), then every fit (plain and
    consistent) on the weighted problem, so a joint of small torques counts at its own
    noise; "none": unweighted. ``friction``: False,
    True or the joint terms to identify (:func:`rnea.kernel.regressor.friction_terms`),
    the others the model's. ``options`` (:class:`rnea.jobs.table.TableOptions`): the units
    and the range of rows of the logs. The result's ``warnings`` are (source, line) pairs
    for stderr (a :class:`rnea.jobs.differentiate.Note` is a note, else a warning); a
    ``warnings`` list, for older callers, gets them too. ``words``: how the report names
    the arguments its advice mentions (:data:`REPORT_PARAMS`; a mapping or a callable,
    such as the command line's flags); None: as the arguments, in backquotes.

    Args:
        model: The prior robot, whose parameters are fitted.
        source: One log or a list of them (paths, ``-`` for stdin, or tables).
        dest: Where the identified robot's YAML goes.
        tau: The measured columns' prefix: ``{tau}1..{tau}n``.
        friction: The joint terms identified too (False, True or the terms).
        ftip: A constant tip wrench (6,) in {n+1}, for logs without ftip columns.
        columns: Other column names (a :class:`rnea.io.columns.ColumnMap`).
        rcond: The relative singular value under which a direction counts as unexcited.
        report: The report's file (.md, .json, .html, else text); None: text on stderr.
        threads: Threads for the compiled core.
        ignore_extra: Read logs with columns for joints past the robot's.
        options: The logs' units and range (a :class:`rnea.jobs.table.TableOptions`).
        method: "consistent" or "ols".
        prior_weight: The weight of the distance to the prior (default
            :data:`rnea.jobs.consistent.DEFAULT_PRIOR_WEIGHT`).
        only: The one link fitted (name, 1-based number, or True for the last).
        holdout: The share of each log's last rows held out (0.3 or "30%").
        validate: Logs only reported on.
        derive: qd and qdd from t and q (a :class:`rnea.jobs.differentiate.Derivation`).
        effort_scale: The measured columns are efforts: "robot", n numbers or NAME=VALUE
            pairs; None: the robot's transmissions.
        weights: "joint" or "none".
        warnings: A list that also gets the result's warnings.
        words: How the report names the arguments its advice mentions.

    Returns:
        The identified parameters, their base set and figures (an
        :class:`Identification`).

    Raises:
        RneaError: A log that cannot be read, a fit no robot file can hold, or an output
            that cannot be written (the report is written first where it can be).
    """
    import contextlib

    from ..io.outputs import atomic_path, check_writable
    from ..model import parse_yaml
    from ..model.yaml_writer import to_yaml
    from . import consistent as cons

    refuse_floating(model, "identify")
    if not rcond > 0 or not rcond < 1:
        raise RneaError(f"`rcond` must be in (0, 1), got {rcond!r}", params=("rcond",))
    if not tau or not tau.replace("_", "a").isalnum():
        raise RneaError(
            f"`tau`: expected a column prefix (letters, digits, _), got {tau!r}", params=("tau",)
        )
    if method not in ("consistent", "ols"):
        raise RneaError(f"`method`: expected consistent or ols, got {method!r}", params=("method",))
    if weights not in WEIGHTS:
        raise RneaError(
            f"`weights`: expected {' or '.join(WEIGHTS)}, got {weights!r}", params=("weights",)
        )
    weight = cons.DEFAULT_PRIOR_WEIGHT if prior_weight is None else float(prior_weight)
    if not (weight >= 0 and np.isfinite(weight)):
        raise RneaError(
            f"`prior_weight` must be a finite number >= 0, got {prior_weight!r}",
            params=("prior_weight",),
        )
    share = None if holdout is None else parse_holdout(holdout)
    only_link = None if only is None or only is False else _only_link(model, only)
    ftip = check_ftip(ftip)
    sources = (
        [source] if isinstance(source, str) or not hasattr(source, "__iter__") else list(source)
    )
    validate = [validate] if isinstance(validate, str) else list(validate or ())
    if not sources:
        raise RneaError("no log to identify from")
    files = [o for o in (dest, report) if o not in (None, "-")]
    for s in sources + validate:
        check_outputs(model, s, files)
    for f in (report, dest):  # before the logs are read and fitted (in the commit's order)
        check_writable(f)
    warnings = [] if warnings is None else warnings
    from .validate import force_rows, refuse_coordinate_scale

    n = len(force_rows(model)[0])  # the measured columns: one per force row
    L = len(real_links(model))  # the links with parameters
    if not model.coordinates.trivial and friction is not None and friction is not False:
        friction = _independent_friction(model, friction, sources, warnings)
    names = reg.parameter_names(model, friction)
    prior = reg.parameters(model, friction)
    p = len(names)
    support = coordinate_support(model, names)
    scale = None
    if effort_scale is not None:
        from ..model.transmission import effort_scale as scales

        scale = scales(model, effort_scale)
        refuse_coordinate_scale(model, scale)
    else:
        from ..model.transmission import robot_scale, scale_note

        scale = robot_scale(model)
        refuse_coordinate_scale(model, scale)
        if scale is not None:
            from .differentiate import Note

            warnings.append(
                (", ".join(map(str, sources)), Note(scale_note(model, scale), ("effort_scale",)))
            )
    reader = _Reader(
        model, tau, friction, ftip, columns, threads, ignore_extra, options, derive, warnings, scale
    )
    acc = Accumulator(n, p, support)
    held = Accumulator(n, p, support) if share is not None else None
    for s in sources:
        if held is None:
            reader.read(s, acc)
        else:
            count = reader.count(s)
            reader.read(s, acc, cut=round(count * (1.0 - share)), rest=held)
    if held is not None:
        from .differentiate import Note

        warnings.append(
            (
                ", ".join(reader.sources),
                Note(
                    f"`holdout` {100 * share:g}%: fitted on the first {100 - 100 * share:g} % of "
                    f"each log's rows ({acc.rows} rows), held out the last {100 * share:g} % "
                    f"({held.rows} rows)",
                    ("holdout",),
                ),
            )
        )
    val = None
    if validate:
        val = Accumulator(n, p, support)
        fit_sources = list(reader.sources)
        for s in validate:
            reader.read(s, val)
        reader.sources = fit_sources
    if only_link is None:
        free = np.arange(p)
    else:
        free = np.concatenate(
            [np.arange(10 * only_link, 10 * only_link + 10), np.arange(10 * L, p)]
        ).astype(int)
    scales = parameter_scales(prior, L, friction)
    result = solve(acc, prior, names, rcond, ", ".join(reader.sources), scales, free)
    w = sigma = w_note = None
    if weights == "joint":
        w, sigma, w_note = joint_weights(acc, result.parameters, result.rank)
        if w is not None:
            acc.weigh(w)
            result = solve(acc, prior, names, rcond, ", ".join(reader.sources), scales, free)
    result.weights, result.joint_sigma, result.weights_note = w, sigma, w_note
    fit_info = {}
    if method == "consistent":
        R = acc.R
        total = acc.weighted_total
        D = np.sqrt((R[:p, :p] ** 2).sum(axis=0))
        D[1e-13 * D.max() >= D] = D.max() if D.max() > 0 else 1.0
        s_full = _fill_scales(scales, total, D)
        if total > 0:
            links = [only_link] if only_link is not None else list(range(L))
            sol = cons.fit(
                R[:p, :p],
                R[:p, p],
                total,
                prior,
                s_full,
                links,
                term_bounds(names, L, free),
                weight=weight,
                starts=[result.parameters],
            )
            pi = sol.parameters
            fit_info = {
                "evaluations": sol.evaluations,
                "start": sol.start,
                "cost": sol.cost,
                "data_cost": sol.data_cost,
                "ols_data_cost": cons.objective(
                    R[:p, :p], R[:p, p], total, result.parameters, prior, s_full, weight
                )[1],
            }
        else:  # every torque zero: nothing to fit, the prior made consistent
            pi = prior.copy()
            pi[: 10 * L] = cons.project(
                prior[: 10 * L].reshape(L, 10), s_full[: 10 * L].reshape(L, 10)
            ).ravel()
            pi[10 * L :] = np.maximum(pi[10 * L :], 0.0)
        result.method = "consistent"
        result.parameters = pi
        result.base_values = combination_values(result.combinations, pi)
        result.residual_rms = np.sqrt(acc.sse(pi) / acc.rows)
    result.consistent = np.array(
        [is_consistent(lo, hi) for _, lo, hi in consistency(model, result.parameters)]
    )
    result.prior_residual_rms = np.sqrt(acc.sse(prior) / acc.rows)
    if held is not None:
        result.held_out = {
            "what": f"held out: the last {100 * share:g} % of each log's rows ({held.rows} rows)",
            "identified": held.metrics(result.parameters),
            "prior": held.metrics(prior),
        }
    if val is not None:
        result.validation = {
            "what": f"validation logs {', '.join(map(str, validate))} ({val.rows} rows)",
            "identified": val.metrics(result.parameters),
            "prior": val.metrics(prior),
        }
    failure = None
    written: list[str] = []
    text = None
    if not np.isfinite(result.parameters).all():
        failure = (
            "the fit gave non-finite parameters (the log's torques or rates are "
            "too large or degenerate)"
        )
    else:
        try:
            d = identified_description(model, result.parameters, friction, written, names)
            text = identified_header(
                model, reader.sources, massless_links(model, result.parameters)
            ) + _body(to_yaml(d))
            parse_yaml(text, dest if dest != "-" else "<stdout>")  # it must load as is
        except RneaError as exc:  # the place (links[k].G) in the robot it would write
            failure = f"{exc.where}: {exc.message}" if exc.where else exc.message
    data = report_data(
        model, result, reader.sources, friction, tau, weight, failure, written, fit_info
    )
    result.report = data
    rep = render_report(report or "report.txt", model, result, data, friction, tau)
    if words is not None:  # the arguments its advice names, in the caller's words
        rep = reword(rep, REPORT_PARAMS, words)
    if report is None:
        sys.stderr.write(rep)
    with contextlib.ExitStack() as stack:  # the robot and the report, or the report alone
        outputs = [(report, rep)] + ([] if failure else [(dest, text)])
        for path, content in outputs:
            if path in (None, "-"):
                continue
            tmp = stack.enter_context(atomic_path(path))
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(content)
    if failure:
        where = f" (report: {report})" if report is not None else ""
        raise RneaError(
            f"{failure}; {result.rank} identifiable combinations of "
            f"{len(free)}, condition number {result.condition:.3g}: no robot "
            f"written{where}",
            ", ".join(reader.sources),
        )
    if dest == "-":
        sys.stdout.write(text)
    return result


__all__ = [
    "Accumulator",
    "Identification",
    "com_shifts",
    "combination_values",
    "identify",
    "joint_weights",
    "parameters_table",
    "regressor_table",
    "report_data",
    "report_text",
    "solve",
    "written_parameters",
]
