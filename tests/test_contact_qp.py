"""The per-row contact QP (rnea.kernel.contact_qp.solve) against independent references: a
conic solver (cvxpy with Clarabel) on random feasible and infeasible rows, the KKT
conditions at its solution, closed forms (the minimum-norm solution, the projection onto a
friction pyramid's face, a centre of pressure on the sole's edge) and the span form of
Caron et al.'s contact wrench cone."""

from __future__ import annotations

import numpy as np
import pytest

from rnea.errors import RneaError
from rnea.kernel import contact_qp as qp

MU = 0.7
FEET = np.array([[0.3, 0.2, -0.45], [0.3, -0.2, -0.45], [-0.3, 0.2, -0.45], [-0.3, -0.2, -0.45]])


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rotation(rng, angle):
    a = rng.normal(size=3)
    a *= rng.uniform(0, angle) / np.linalg.norm(a)
    th = np.linalg.norm(a)
    K = skew(a / th)
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def contact_columns(points):
    """(6, 3) per point: the wrench (m, f) about {0}'s origin of a force f at the point."""
    return [np.vstack([skew(p), np.eye(3)]) for p in points]


def rows(N, seed, surfaces=0, disturb=0.0, angle=0.3):
    """A, b, R, blocks: four point feet (the last ``surfaces`` of them soles) with contact
    frames tilted up to ``angle`` rad; b from wrenches inside the cones, plus a random
    disturbance of size ``disturb``."""
    rng = np.random.default_rng(seed)
    blocks = [("point", MU, None)] * (4 - surfaces) + [
        ("surface", MU, (-0.1, 0.15, -0.05, 0.06))
    ] * surfaces
    m = 3 * (4 - surfaces) + 6 * surfaces
    A = np.zeros((N, 6, m))
    R = np.zeros((N, 4, 3, 3))
    b = np.zeros((N, 6))
    for n in range(N):
        cols = contact_columns(FEET + rng.normal(scale=0.05, size=(4, 3)))
        x = []
        j = 0
        for c, (kind, mu, sole) in enumerate(blocks):
            R[n, c] = rotation(rng, angle)
            if kind == "point":
                A[n, :, j : j + 3] = cols[c]
                fn = rng.uniform(0, 100)
                ft = rng.normal(size=2)
                ft *= rng.uniform(0, mu) * fn / np.linalg.norm(ft)
                x.append(R[n, c] @ np.r_[ft, fn])
                j += 3
            else:
                # the moment about the contact point, carried to {0}'s origin: [I, [p]x; 0, I]
                A[n, :, j : j + 6] = np.hstack([np.vstack([np.eye(3), np.zeros((3, 3))]), cols[c]])
                gen = qp.surface_generators(mu, sole)
                wl = gen @ rng.uniform(0, 20, gen.shape[1])
                x.append(np.r_[R[n, c] @ wl[:3], R[n, c] @ wl[3:]])
                j += 6
        b[n] = A[n] @ np.concatenate(x) + disturb * rng.normal(size=6)
    return A, b, R, blocks


def reference(A, b, G, w=None, feasible=True):
    """cvxpy (Clarabel) per row: min sum w x^2 s.t. A x = b, G x <= 0 (feasible=True), else
    min ||A x - b||^2 s.t. G x <= 0; None where it fails."""
    cp = pytest.importorskip("cvxpy")
    m = A.shape[1]
    w = np.ones(m) if w is None else w
    x = cp.Variable(m)
    if feasible:
        prob = cp.Problem(
            cp.Minimize(cp.sum(cp.multiply(w, cp.square(x)))), [A @ x == b, G @ x <= 0]
        )
    else:
        prob = cp.Problem(cp.Minimize(cp.sum_squares(A @ x - b)), [G @ x <= 0])
    try:
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    except cp.error.SolverError:
        return None
    return x.value if prob.status == "optimal" else None


def kkt_residual(A, G, x, w=None):
    """The least ||2 W x + A^T mu + G_act^T lam|| over mu and lam >= 0 (lam only on the
    faces x is on): zero at a minimiser, by the KKT conditions."""
    lsq_linear = pytest.importorskip("scipy.optimize").lsq_linear
    m = len(x)
    w = np.ones(m) if w is None else w
    g = 2 * w * x
    act = G @ x >= -1e-7 * np.linalg.norm(x)
    C = np.hstack([A.T, G[act].T])
    lb = np.r_[np.full(6, -np.inf), np.zeros(act.sum())]
    r = lsq_linear(C, -g, bounds=(lb, np.full(len(lb), np.inf)), tol=1e-14, lsmr_tol="auto")
    return np.linalg.norm(C @ r.x + g) / np.linalg.norm(g), act.sum()


def test_random_feasible_rows_match_a_conic_solver_and_meet_kkt():
    """Tilted contact frames, some rows with the minimum-norm solution outside the cones."""
    A, b, R, blocks = rows(60, seed=11, angle=0.5)
    res = qp.solve(A, b, blocks, rotations=R)
    G, _ = qp.face_matrix(blocks, R)
    assert res.ok.all()
    constrained = 0
    for n in range(len(A)):
        ref = reference(A[n], b[n], G[n])
        assert np.abs(res.x[n] - ref).max() <= 1e-6 * np.abs(ref).max()
        kkt, active = kkt_residual(A[n], G[n], res.x[n])
        assert kkt <= 1e-8
        constrained += active > 0
        assert (G[n] @ res.x[n]).max() <= 1e-9 * np.linalg.norm(res.x[n])
    assert constrained >= 10  # the test exercises the active set
    assert np.abs(res.residual).max() <= 1e-9 * np.abs(b).max()


def test_infeasible_rows_least_residual_and_flagged():
    A, b, R, blocks = rows(40, seed=12, disturb=60.0)
    res = qp.solve(A, b, blocks, rotations=R)
    G, _ = qp.face_matrix(blocks, R)
    assert (~res.ok).sum() >= 5
    for n in np.flatnonzero(~res.ok):
        ref = reference(A[n], b[n], G[n], feasible=False)
        best = np.linalg.norm(A[n] @ ref - b[n])
        got = np.linalg.norm(res.residual[n])
        assert best > 1e-3  # really infeasible
        assert got <= best * (1 + 1e-6) + 1e-9
        assert (G[n] @ res.x[n]).max() <= 1e-9 * np.linalg.norm(res.x[n])
        np.testing.assert_allclose(res.residual[n], b[n] - A[n] @ res.x[n], atol=1e-12)
    # the feasible rows of the batch meet the equations
    assert np.abs(res.residual[res.ok]).max() <= 1e-9 * np.abs(b).max()


def test_surface_contacts_match_a_conic_solver():
    A, b, R, blocks = rows(30, seed=13, surfaces=2, angle=0.4)
    res = qp.solve(A, b, blocks, rotations=R)
    G, _ = qp.face_matrix(blocks, R)
    assert res.ok.all()
    for n in range(len(A)):
        ref = reference(A[n], b[n], G[n])
        assert np.abs(res.x[n] - ref).max() <= 1e-6 * np.abs(ref).max()
        assert kkt_residual(A[n], G[n], res.x[n])[0] <= 1e-8


def test_minimum_norm_when_no_face_is_active():
    """Level feet under a base that only needs weight: the pseudo-inverse's solution."""
    A = np.stack(contact_columns(FEET), 0).transpose(1, 0, 2).reshape(6, 12)[None]
    b = np.array([[2.0, -3.0, 0.5, 1.0, -2.0, 300.0]])
    R = np.broadcast_to(np.eye(3), (1, 4, 3, 3))
    res = qp.solve(A, b, [("point", MU, None)] * 4, rotations=R)
    expected = np.linalg.pinv(A[0]) @ b[0]
    assert res.ok[0]
    np.testing.assert_allclose(res.x[0], expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_friction_needed_hits_the_cone_and_beyond_it_projects():
    """One point contact at the origin, so x = the force b asks for: on the pyramid's side it
    is feasible; past it, the least residual is the projection onto that side."""
    A = np.vstack([np.zeros((3, 3)), np.eye(3)])[None].repeat(3, 0)
    R = np.broadcast_to(np.eye(3), (3, 1, 3, 3))
    b = np.array(
        [
            [0, 0, 0, MU * 50.0, 0, 50.0],
            [0, 0, 0, MU * 50.0, -MU * 50.0, 50.0],
            [0, 0, 0, 60.0, 5.0, 50.0],
        ]
    )
    res = qp.solve(A, b, [("point", MU, None)], rotations=R)
    assert res.ok[:2].all()
    assert not res.ok[2]
    np.testing.assert_allclose(res.x[:2], b[:2, 3:], atol=1e-9)
    f = b[2, 3:]
    n = np.array([1.0, 0.0, -MU]) / np.hypot(1, MU)
    np.testing.assert_allclose(res.x[2], f - (n @ f) * n, atol=1e-5)


def test_every_force_of_the_exact_cone_is_accepted():
    """The pyramid circumscribes |f_t| <= mu f_n: a force on the exact cone's boundary, in
    any tangential direction and a tilted contact frame, is feasible; one 1 % outside the
    pyramid's side is not."""
    rng = np.random.default_rng(21)
    N = 200
    R = np.stack([rotation(rng, 1.0) for _ in range(N)])[:, None]
    ang = rng.uniform(0, 2 * np.pi, N)
    fn = rng.uniform(1, 100, N)
    local = np.stack([MU * fn * np.cos(ang), MU * fn * np.sin(ang), fn], 1)
    f = np.einsum("nij,nj->ni", R[:, 0], local)
    A = np.vstack([np.zeros((3, 3)), np.eye(3)])[None].repeat(N, 0)
    b = np.concatenate([np.zeros((N, 3)), f], axis=1)
    res = qp.solve(A, b, [("point", MU, None)], rotations=R)
    assert res.ok.all()
    out = np.stack([1.01 * MU * fn, np.zeros(N), fn], 1)
    b_out = np.concatenate([np.zeros((N, 3)), np.einsum("nij,nj->ni", R[:, 0], out)], axis=1)
    assert not qp.solve(A, b_out, [("point", MU, None)], rotations=R).ok.any()


def test_friction_redistributes_between_feet():
    """Two level feet, a sideways push: the minimum-norm split would overload one foot's
    friction; the QP keeps both inside, one on its cone's side."""
    pts = np.array([[0.0, 0.3, 0.0], [0.0, -0.3, 0.0]])
    A = np.hstack(contact_columns(pts))[None]
    # weight 100 N with the centre of pressure near foot 1 (f_z 83 N and 17 N), and a 40 N
    # push along y, the line through the feet: only its split between them is free
    b = np.array([[0.2 * 100, 0.0, 0.0, 0.0, 40.0, 100.0]])
    R = np.broadcast_to(np.eye(3), (1, 2, 3, 3))
    res = qp.solve(A, b, [("point", 0.5, None)] * 2, rotations=R)
    f = res.x[0].reshape(2, 3)
    assert res.ok[0]
    free = np.linalg.pinv(A[0]) @ b[0]
    assert abs(free[4]) > 0.5 * free[5]  # the even split breaks foot 2's cone
    assert np.isclose(abs(f[1, 1]), 0.5 * f[1, 2], rtol=1e-9)
    assert (np.abs(f[:, :2]) <= 0.5 * f[:, 2:] * (1 + 1e-9)).all()
    G, _ = qp.face_matrix([("point", 0.5, None)] * 2, R)
    ref = reference(A[0], b[0], G[0])
    np.testing.assert_allclose(res.x[0], ref, atol=1e-6)


def test_centre_of_pressure_on_the_sole_edge():
    """One sole, x = the wrench b asks for: a centre of pressure on the rectangle's edge is
    feasible, one just outside is not (and is pulled back onto the edge)."""
    sole = (-0.1, 0.15, -0.05, 0.06)
    fz = 200.0
    A = np.eye(6)[None].repeat(3, 0)
    R = np.broadcast_to(np.eye(3), (3, 1, 3, 3))
    # a force fz at (px, py) has the moment (py fz, -px fz, 0) about the contact point
    b = np.array(
        [
            [0.06 * fz, -0.15 * fz, 0, 0, 0, fz],
            [-0.05 * fz, 0.1 * fz, 0, 0, 0, fz],
            [0, -0.16 * fz, 0, 0, 0, fz],
        ]
    )
    res = qp.solve(A, b, [("surface", MU, sole)], rotations=R)
    assert res.ok[:2].all()
    assert not res.ok[2]
    np.testing.assert_allclose(res.x[:2], b[:2], atol=1e-9 * fz)
    cop_x = -res.x[2, 1] / res.x[2, 5]
    assert cop_x == pytest.approx(0.15, abs=1e-6)


def test_face_form_is_the_span_of_the_corner_forces():
    """Caron et al.'s 16 faces (the yaw bound among them) describe the cone of the corner
    forces in the friction pyramid: each generator on the faces' side, each face tight on
    at least 5 generators (a facet of a 6-D cone), and random wrenches inside the faces are
    non-negative combinations of the generators (scipy's nnls), those outside are not."""
    nnls = pytest.importorskip("scipy.optimize").nnls
    rng = np.random.default_rng(3)
    for mu, sole in [(0.7, (-0.1, 0.15, -0.05, 0.06)), (0.4, (0.02, 0.3, -0.2, -0.1))]:
        F = qp.surface_faces(mu, sole)
        V = qp.surface_generators(mu, sole)
        on = F @ V
        assert on.max() <= 1e-12
        assert ((np.abs(on[:16]) <= 1e-12).sum(axis=1) >= 5).all()
        inside = outside = 0
        for _ in range(400):
            wr = V @ rng.uniform(0, 1, 16) + rng.normal(scale=0.3, size=6)
            res = nnls(V, wr)[1]
            if (F @ wr).max() <= -1e-9:
                inside += 1
                assert res <= 1e-9
            elif (F @ wr).max() >= 1e-6:
                outside += 1
                assert res >= 1e-9
        assert inside >= 20
        assert outside >= 20


def test_inactive_contacts_carry_nothing():
    A, b, R, blocks = rows(20, seed=14)
    active = np.ones((20, 4), bool)
    active[::2, 1] = False
    active[1::4, 3] = False
    # b the others can supply
    b = b.copy()
    for n in range(20):
        keep = np.repeat(active[n], 3)
        x = np.linalg.lstsq(A[n][:, keep], b[n], rcond=None)[0]
        b[n] = A[n][:, keep] @ x
    res = qp.solve(A, b, blocks, active=active, rotations=R)
    for n in range(20):
        off = np.repeat(~active[n], 3)
        assert (res.x[n, off] == 0).all()
        on = [c for c in range(4) if active[n, c]]
        keep = np.repeat(active[n], 3)
        alone = qp.solve(
            A[n : n + 1][:, :, keep],
            b[n : n + 1],
            [blocks[c] for c in on],
            rotations=R[n : n + 1, on],
        )
        np.testing.assert_allclose(
            res.x[n, keep], alone.x[0], rtol=0, atol=1e-12 * np.abs(alone.x).max()
        )
        assert res.ok[n] == alone.ok[0]


def test_weights_move_the_load():
    A, b, R, blocks = rows(10, seed=15, angle=0.05)
    w = np.ones(12)
    w[0:3] = 10.0
    res = qp.solve(A, b, blocks, weights=w, rotations=R)
    plain = qp.solve(A, b, blocks, rotations=R)
    G, _ = qp.face_matrix(blocks, R)
    assert (np.linalg.norm(res.x[:, :3], axis=1) < np.linalg.norm(plain.x[:, :3], axis=1)).all()
    for n in range(10):
        ref = reference(A[n], b[n], G[n], w=w)
        assert np.abs(res.x[n] - ref).max() <= 1e-6 * np.abs(ref).max()


def test_two_diagonal_feet_rank_deficient_but_consistent():
    """Two point feet cannot make a moment about the line through them: A has rank 5, and
    a b from forces inside the cones is still met exactly."""
    A, _b, R, blocks = rows(20, seed=16, angle=0.2)
    A2 = np.concatenate([A[:, :, 0:3], A[:, :, 9:12]], axis=2)
    rng = np.random.default_rng(5)
    x = np.zeros((20, 6))
    for n in range(20):
        for j, c in enumerate((0, 3)):
            fn = rng.uniform(10, 100)
            x[n, 3 * j : 3 * j + 3] = R[n, c] @ np.r_[0.3 * fn * rng.uniform(-1, 1, 2), fn]
    b2 = np.einsum("nij,nj->ni", A2, x)
    res = qp.solve(A2, b2, [blocks[0], blocks[3]], rotations=R[:, [0, 3]])
    assert np.linalg.matrix_rank(A2[0]) == 5
    assert res.ok.all()
    assert np.abs(res.residual).max() <= 1e-9 * np.abs(b2).max()
    G, _ = qp.face_matrix([blocks[0], blocks[3]], R[:, [0, 3]])
    for n in range(20):
        ref = reference(A2[n], b2[n], G[n])
        assert np.abs(res.x[n] - ref).max() <= 1e-6 * np.abs(ref).max()


def test_free_contacts_are_least_squares_and_threads_agree():
    A, b, R, blocks = rows(40, seed=17, surfaces=1)
    free = [("free", MU, None) if k == "surface" else (k, mu, s) for k, mu, s in blocks]
    res = qp.solve(A, b, free, rotations=R, threads=2)
    one = qp.solve(A, b, free, rotations=R, threads=1)
    np.testing.assert_array_equal(res.x, one.x)
    assert res.ok.all()
    # only free contacts: the minimum-norm solution, no rotations needed
    A6 = A[:, :, 9:15]
    r6 = qp.solve(A6, b, [("free", 0.0, None)])
    for n in range(3):
        np.testing.assert_allclose(r6.x[n], np.linalg.solve(A6[n], b[n]), rtol=1e-10)


def test_non_finite_rows_are_nan_and_not_ok():
    A, b, R, blocks = rows(5, seed=18)
    b[2, 0] = np.nan
    res = qp.solve(A, b, blocks, rotations=R)
    assert np.isnan(res.x[2]).all()
    assert not res.ok[2]
    assert res.ok[[0, 1, 3, 4]].all()


def test_blocks_from_tuples_and_objects():
    class Spec:
        kind, mu, sole = "surface", 0.4, (0, 0.2, -0.1, 0.1)

    assert qp.block(("point",)) == qp.Block("point", 0.7, None)
    assert qp.block(("point", 0.5)) == qp.Block("point", 0.5, None)
    assert qp.block(Spec()) == qp.Block("surface", 0.4, (0.0, 0.2, -0.1, 0.1))
    assert [s.stop for s in qp.columns([("point",), Spec(), ("free",)])] == [3, 9, 15]


@pytest.mark.parametrize(
    ("kw", "fragment"),
    [
        ({"blocks": [("corner", 0.7, None)]}, "contact kind"),
        ({"blocks": [("point", -1.0, None)]}, "mu must be"),
        ({"blocks": [("surface", 0.7, (0.1, 0.0, 0.0, 0.1))]}, "sole must be"),
        ({"weights": np.zeros(3)}, "weights must be"),
        ({"active": np.ones((2, 2), bool)}, "active must be"),
        ({"rotations": None}, "rotation"),
    ],
)
def test_bad_input_is_one_line(kw, fragment):
    args = {
        "A": np.zeros((2, 6, 3)),
        "b": np.zeros((2, 6)),
        "blocks": [("point", 0.7, None)],
        "rotations": np.broadcast_to(np.eye(3), (2, 1, 3, 3)),
    }
    args.update(kw)
    with pytest.raises(RneaError, match=fragment):
        qp.solve(**args)
