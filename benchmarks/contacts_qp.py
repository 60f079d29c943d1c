"""The contact QP target (issue: "point feet on a quadruped, four in stance: at least
200 000 rows/s on these 2 cores, a QP per row"): rnea.kernel.contact_qp.solve on a batch of
quadruped stance rows with the exact friction cones (the compiled core, and its numpy
reference in turn with it), beside per-row libraries on a sample of
the same rows (Clarabel on the same SOCP; quadprog, DAQP and ProxSuite's dense batched
solve_in_parallel on the QP of the four-sided pyramid that circumscribes the cones, which
is all a QP solver can take; each skipped with a note when not installed), the share of rows
whose minimum-norm solution already lies in the cones and the largest cone violation of the
returned forces.

The rows: four feet near the corners of a 0.6 m x 0.4 m stance 0.45 m under the base, each
foot's normal tilted up to ~10 degrees from {0}'s z, the base tilted likewise; b = A x_true
with x_true forces inside the exact friction cones (mu 0.7, normal forces 0..150 N), and a
tenth of the rows with b moved off by a 20 N / 20 N m disturbance (some infeasible).
"""

from __future__ import annotations

import contextlib

import numpy as np

from .common import best, best_interleaved, have, section

MU = 0.7
FEET = np.array([[0.3, 0.2, -0.45], [0.3, -0.2, -0.45], [-0.3, 0.2, -0.45], [-0.3, -0.2, -0.45]])


def _skew(v):
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def _small_rotations(rng, shape, angle):
    """Rotations by random axes and angles up to ``angle`` (rad), Rodrigues' formula."""
    a = rng.normal(size=(*shape, 3))
    a *= rng.uniform(0, angle, shape)[..., None] / np.linalg.norm(a, axis=-1, keepdims=True)
    th = np.linalg.norm(a, axis=-1)[..., None, None]
    K = _skew(a / np.maximum(th[..., 0], 1e-300))
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def quadruped_rows(N, seed=0, disturbed=0.1):
    """A (N, 6, 12), b (N, 6), rotations (N, 4, 3, 3): the base's equations in {b} of four
    point feet's forces in {0} (the moment about the base's origin first)."""
    rng = np.random.default_rng(seed)
    Rb = _small_rotations(rng, (N,), 0.15)
    Rc = _small_rotations(rng, (N, 4), 0.15)
    r = FEET + rng.normal(scale=0.03, size=(N, 4, 3))  # foot - base origin, in {0}
    A = np.zeros((N, 6, 12))
    RbT = Rb.transpose(0, 2, 1)
    for c in range(4):
        A[:, :3, 3 * c : 3 * c + 3] = RbT @ _skew(r[:, c])
        A[:, 3:, 3 * c : 3 * c + 3] = RbT
    fn = rng.uniform(0, 150, (N, 4))
    ang = rng.uniform(0, 2 * np.pi, (N, 4))
    ft = MU * fn * np.sqrt(rng.uniform(0, 1, (N, 4)))
    f_local = np.stack([ft * np.cos(ang), ft * np.sin(ang), fn], -1)
    x = np.einsum("ncij,ncj->nci", Rc, f_local).reshape(N, 12)
    b = np.einsum("nij,nj->ni", A, x)
    off = rng.uniform(size=N) < disturbed
    b[off] += rng.normal(scale=20.0, size=(off.sum(), 6))
    return A, b, Rc


def bench_contacts_qp(rep, N, thread_counts, sample=2000):
    from rnea.kernel import contact_qp

    section(f"contact QP: {N:,} rows, four point feet, threads {thread_counts}")
    A, b, R = quadruped_rows(N)
    blocks = [("point", MU, None)] * 4
    res = None
    for k in thread_counts:
        # the compiled core and the numpy reference (compiled=False) in turn, best of 3
        t = best_interleaved(
            {
                c: lambda k=k, c=c: contact_qp.solve(
                    A, b, blocks, rotations=R, threads=k, compiled=c
                )
                for c in (True, False)
            },
            3,
        )
        rate = N / t[True]
        rep.add(
            f"contact QP, four point feet, {N:,} rows, {k} thread(s)",
            f"{rate:,.0f} rows/s",
            f"numpy (compiled=False) {N / t[False]:,.0f} rows/s",
            f"{t[False] / t[True]:.1f}x",
            ">= 200 000 rows/s on 2 cores" if k == 2 else "",
            rate >= 200_000 if k == 2 else None,
        )
        res = contact_qp.solve(A, b, blocks, rotations=R, threads=k)
    G, _ = contact_qp.face_matrix(blocks, R)
    minnorm = np.einsum(
        "nji,nj->ni", A, np.linalg.solve(A @ A.transpose(0, 2, 1), b[..., None])[..., 0]
    )
    rep.note(
        f"contact QP rows: {(cone_gap(minnorm, R) <= 0).all(axis=1).mean():.0%} minimum-norm "
        f"inside the exact cones, {res.ok.mean():.0%} feasible; the returned forces' largest "
        f"(|f_t| - mu f_n) / |f|: {cone_gap(res.x, R).max():.1e} (the pyramid allows "
        f"{(np.sqrt(2) - 1) * MU / np.sqrt(1 + 2 * MU**2):.3f})"
    )
    S = slice(0, min(sample, N))
    for name, fn in _references().items():
        t = best(lambda fn=fn: fn(A[S], b[S], G[S], R[S]), 1)
        rep.add(f"contact QP per row by {name}, {S.stop:,} rows", f"{S.stop / t:,.0f} rows/s")


def cone_gap(x, R):
    """(N, 4) (|f_t| - mu f_n) / |f| of each foot's force (0 for a zero force)."""
    f = np.einsum("ncji,ncj->nci", R, x.reshape(len(x), 4, 3))
    size = np.linalg.norm(f, axis=-1)
    g = np.hypot(f[..., 0], f[..., 1]) - MU * f[..., 2]
    return np.where(size > 0, g / np.where(size > 0, size, 1.0), 0.0)


def _references():
    """Per-row solvers: minimise x.x s.t. A x = b and the exact cones (Clarabel), or the
    pyramid G x <= 0 (the QP solvers)."""
    out = {}
    if have("clarabel"):
        out["Clarabel (SOCP, exact cones)"] = _clarabel
    if have("quadprog"):
        out["quadprog (pyramid QP)"] = _quadprog
    if have("daqp"):
        out["DAQP (pyramid QP)"] = _daqp
    if have("proxsuite"):
        out["ProxSuite solve_in_parallel (pyramid QP)"] = _proxsuite
    return out


def _clarabel(A, b, G, R):
    import clarabel
    from scipy import sparse

    m = A.shape[2]
    P = sparse.identity(m, format="csc") * 2.0
    s = clarabel.DefaultSettings()
    s.verbose = False
    # the second-order cone (mu f_n, f_t1, f_t2) of each foot: s = -M x with M = -[mu n; t1; t2]
    cones = [clarabel.ZeroConeT(6)] + [clarabel.SecondOrderConeT(3)] * 4
    for n in range(len(A)):
        M = np.zeros((12, m))
        for c in range(4):
            Rc = R[n, c]
            M[3 * c : 3 * c + 3, 3 * c : 3 * c + 3] = -np.vstack(
                [MU * Rc[:, 2], Rc[:, 0], Rc[:, 1]]
            )
        Aq = sparse.csc_matrix(np.vstack([A[n], M]))
        clarabel.DefaultSolver(P, np.zeros(m), Aq, np.r_[b[n], np.zeros(12)], cones, s).solve()


def _quadprog(A, b, G, R):
    import quadprog

    m = A.shape[2]
    H = np.eye(m)
    c = np.zeros(6 + G.shape[1])
    for n in range(len(A)):
        c[:6] = b[n]
        # quadprog: min x'Hx/2 - a'x s.t. C'x >= c, the first meq equalities; ValueError
        # on an infeasible row
        with contextlib.suppress(ValueError):
            quadprog.solve_qp(H, np.zeros(m), np.vstack([A[n], -G[n]]).T, c, 6)


def _daqp(A, b, G, R):
    import daqp

    m = A.shape[2]
    H = np.eye(m)
    p = G.shape[1]
    sense = np.r_[np.full(6, 5), np.zeros(p)].astype(np.intc)  # 5: equality
    for n in range(len(A)):
        C = np.vstack([A[n], G[n]])
        upper = np.r_[b[n], np.zeros(p)]
        lower = np.r_[b[n], np.full(p, -1e30)]
        daqp.solve(H, np.zeros(m), C, upper, lower, sense)


def _proxsuite(A, b, G, R):
    import proxsuite

    n_rows, _, m = A.shape
    p = G.shape[1]
    qps = proxsuite.proxqp.dense.BatchQP()
    H = np.eye(m)
    for n in range(n_rows):
        qp = qps.init_qp_in_place(m, 6, p)
        qp.settings.eps_abs = 1e-9
        qp.init(H, np.zeros(m), A[n], b[n], G[n], np.full(p, -1e30), np.zeros(p))
    proxsuite.proxqp.dense.solve_in_parallel(qps=qps, num_threads=2)
