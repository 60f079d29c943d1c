"""The per-row contact QP (rnea.kernel.contact_qp.solve) against independent references: a
conic solver (cvxpy with Clarabel) on random feasible and infeasible rows with the exact
friction cones (second-order cones), closed forms (the minimum-norm solution, the
projection onto the exact cone, a centre of pressure on the sole's edge) and the span form
of Caron et al.'s contact wrench cone."""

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
                gen = qp.surface_rays(mu, sole)  # corner forces inside their exact cones
                wl = gen @ rng.uniform(0, 10, gen.shape[1])
                x.append(np.r_[R[n, c] @ wl[:3], R[n, c] @ wl[3:]])
                j += 6
        b[n] = A[n] @ np.concatenate(x) + disturb * rng.normal(size=6)
    return A, b, R, blocks


def reference(A, b, R, blocks, w=None, feasible=True):
    """cvxpy (Clarabel) per row: min sum w x^2 s.t. A x = b and x in the contacts' models
    (feasible=True), else min ||A x - b||^2 over them; R (k, 3, 3) the contact frames. A
    point's force in its exact cone (a second-order cone). A sole: for feasible rows Caron
    et al.'s faces (the CWC) and its net force in the exact cone; for the least residual
    the wrench of four corner forces, each in its exact cone. None where it fails."""
    cp = pytest.importorskip("cvxpy")
    m = A.shape[1]
    w = np.ones(m) if w is None else w
    x = cp.Variable(m)
    cons = []
    for c, s in enumerate(qp.columns(blocks)):
        kind, mu, sole = qp.block(blocks[c])
        if kind == "free":
            continue
        f = x[s] if kind == "point" else x[s.start + 3 : s.stop]
        fl = R[c].T @ f
        cons.append(cp.SOC(mu * fl[2], fl[:2]))
        if kind == "surface" and feasible:
            F = qp.surface_faces(mu, sole)
            cons.append(F[:, :3] @ (R[c].T @ x[s.start : s.start + 3]) + F[:, 3:] @ fl <= 0)
        elif kind == "surface":
            x0, x1, y0, y1 = sole
            ys = [cp.Variable(3) for _ in range(4)]
            cons += [cp.SOC(mu * y[2], y[:2]) for y in ys]
            corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            moment = sum(skew(np.array([px, py, 0.0])) @ y for (px, py), y in zip(corners, ys))
            cons += [R[c].T @ x[s.start : s.start + 3] == moment, fl == sum(ys)]
    if feasible:
        prob = cp.Problem(cp.Minimize(cp.sum(cp.multiply(w, cp.square(x)))), [A @ x == b, *cons])
    else:
        prob = cp.Problem(cp.Minimize(cp.sum_squares(A @ x - b)), cons)
    try:
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-11)
    except cp.error.SolverError:
        return None
    # Clarabel's "optimal_inaccurate" misses its 1e-12 tolerances, still well inside 1e-6
    return x.value if prob.status in ("optimal", "optimal_inaccurate") else None


def cone_gap(x, R, blocks):
    """The largest |f_t| - mu f_n of the point forces and the soles' net forces in x, over
    the row's |x|."""
    out = -np.inf
    for c, s in enumerate(qp.columns(blocks)):
        kind, mu, _ = qp.block(blocks[c])
        if kind == "free":
            continue
        fl = R[c].T @ (x[s] if kind == "point" else x[s.start + 3 : s.stop])
        out = max(out, (np.hypot(fl[0], fl[1]) - mu * fl[2]) / np.linalg.norm(x))
    return out


def test_random_feasible_rows_match_a_conic_solver():
    """Tilted contact frames, many rows with the minimum-norm solution outside the cones: the
    same minimiser as the SOCP, every force inside its exact cone."""
    A, b, R, blocks = rows(60, seed=11, angle=0.5)
    res = qp.solve(A, b, blocks, rotations=R)
    assert res.ok.all()
    constrained = 0
    for n in range(len(A)):
        ref = reference(A[n], b[n], R[n], blocks)
        assert abs(res.x[n] @ res.x[n] - ref @ ref) <= 1e-6 * (ref @ ref)
        assert np.abs(res.x[n] - ref).max() <= 1e-6 * np.abs(ref).max()
        gap = cone_gap(res.x[n], R[n], blocks)
        assert gap <= 1e-12
        constrained += gap > -1e-9
    assert constrained >= 10  # the test exercises the cones' boundary
    assert np.abs(res.residual).max() <= 1e-9 * np.abs(b).max()


def test_infeasible_rows_least_residual_and_flagged():
    A, b, R, blocks = rows(40, seed=12, disturb=60.0)
    res = qp.solve(A, b, blocks, rotations=R)
    assert (~res.ok).sum() >= 5
    for n in np.flatnonzero(~res.ok):
        assert reference(A[n], b[n], R[n], blocks) is None  # really infeasible
        ref = reference(A[n], b[n], R[n], blocks, feasible=False)
        best = np.linalg.norm(A[n] @ ref - b[n])
        got = np.linalg.norm(res.residual[n])
        assert best > 1e-3
        assert abs(got - best) <= 1e-6 * best + 1e-9
        assert cone_gap(res.x[n], R[n], blocks) <= 1e-12
        np.testing.assert_allclose(res.residual[n], b[n] - A[n] @ res.x[n], atol=1e-12)
    # the feasible rows of the batch meet the equations, as the SOCP says they can
    assert np.abs(res.residual[res.ok]).max() <= 1e-9 * np.abs(b).max()
    for n in np.flatnonzero(res.ok)[:10]:
        assert reference(A[n], b[n], R[n], blocks) is not None


@pytest.mark.parametrize("disturb", [0.0, 40.0])
def test_surface_contacts_match_a_conic_solver(disturb):
    """Two soles and two point feet: feasible rows as the SOCP of the soles' CWC with their
    net forces in the exact cone, infeasible ones the least residual of corner forces in
    their exact cones."""
    A, b, R, blocks = rows(30, seed=13, surfaces=2, angle=0.4, disturb=disturb)
    res = qp.solve(A, b, blocks, rotations=R)
    G, _ = qp.face_matrix(blocks, R)
    if not disturb:
        assert res.ok.all()
    assert (~res.ok).sum() >= (3 if disturb else 0)
    for n in range(len(A)):
        # rows with a sole: the exact cones by outer approximation, to 1e-9 of |x|
        assert cone_gap(res.x[n], R[n], blocks) <= 1e-9
        assert (G[n] @ res.x[n]).max() <= 1e-9 * np.linalg.norm(res.x[n])
        if res.ok[n]:
            ref = reference(A[n], b[n], R[n], blocks)
            assert abs(res.x[n] @ res.x[n] - ref @ ref) <= 1e-6 * (ref @ ref)
            assert np.abs(res.x[n] - ref).max() <= 1e-5 * np.abs(ref).max()
        else:
            assert reference(A[n], b[n], R[n], blocks) is None
            ref = reference(A[n], b[n], R[n], blocks, feasible=False)
            best = np.linalg.norm(A[n] @ ref - b[n])
            assert abs(np.linalg.norm(res.residual[n]) - best) <= 1e-6 * best + 1e-9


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
    """One point contact at the origin, so x = the force b asks for: on the exact cone's
    boundary (along a tangent axis, and along a diagonal) it is feasible; past it, the least
    residual is the force's projection onto the cone (closed form)."""
    A = np.vstack([np.zeros((3, 3)), np.eye(3)])[None].repeat(3, 0)
    R = np.broadcast_to(np.eye(3), (3, 1, 3, 3))
    diag = MU * 50.0 / np.sqrt(2)
    b = np.array(
        [
            [0, 0, 0, MU * 50.0, 0, 50.0],
            [0, 0, 0, diag, -diag, 50.0],
            [0, 0, 0, 60.0, 5.0, 50.0],
        ]
    )
    res = qp.solve(A, b, [("point", MU, None)], rotations=R)
    assert res.ok[:2].all()
    assert not res.ok[2]
    np.testing.assert_allclose(res.x[:2], b[:2, 3:], atol=1e-9)
    f = b[2, 3:]
    t = np.hypot(f[0], f[1])
    fn = (MU * t + f[2]) / (1 + MU**2)  # the nearest point of the cone's boundary ray
    expected = np.r_[MU * fn * f[:2] / t, fn]
    np.testing.assert_allclose(res.x[2], expected, atol=1e-7)


def test_every_force_of_the_exact_cone_is_accepted_and_no_more():
    """A force on the exact cone's boundary, in any tangential direction and a tilted contact
    frame, is feasible; one 0.1 % past it (on the pyramid's diagonal the old four-sided
    cone accepted up to sqrt(2) mu f_n) is not."""
    rng = np.random.default_rng(21)
    N = 200
    R = np.stack([rotation(rng, 1.0) for _ in range(N)])[:, None]
    ang = rng.uniform(0, 2 * np.pi, N)
    fn = rng.uniform(1, 100, N)
    A = np.vstack([np.zeros((3, 3)), np.eye(3)])[None].repeat(N, 0)
    blocks = [("point", MU, None)]
    for scale, ok in ((1.0, True), (1.001, False)):
        local = np.stack([scale * MU * fn * np.cos(ang), scale * MU * fn * np.sin(ang), fn], 1)
        f = np.einsum("nij,nj->ni", R[:, 0], local)
        b = np.concatenate([np.zeros((N, 3)), f], axis=1)
        res = qp.solve(A, b, blocks, rotations=R)
        assert (res.ok == ok).all()
    diagonal = np.stack([MU * fn, MU * fn, fn], 1) * 0.99  # inside the pyramid
    b = np.concatenate([np.zeros((N, 3)), np.einsum("nij,nj->ni", R[:, 0], diagonal)], axis=1)
    res = qp.solve(A, b, blocks, rotations=R)
    assert not res.ok.any()
    for n in range(N):
        assert cone_gap(res.x[n], R[n], blocks) <= 1e-12


def test_friction_redistributes_between_feet():
    """Two level feet, a sideways push: the minimum-norm split would overload one foot's
    friction; the QP keeps both inside, one on its cone's boundary."""
    pts = np.array([[0.0, 0.3, 0.0], [0.0, -0.3, 0.0]])
    A = np.hstack(contact_columns(pts))[None]
    # weight 100 N with the centre of pressure near foot 1 (f_z 83 N and 17 N), and a 40 N
    # push along y, the line through the feet: only its split between them is free
    b = np.array([[0.2 * 100, 0.0, 0.0, 0.0, 40.0, 100.0]])
    R = np.broadcast_to(np.eye(3), (1, 2, 3, 3))
    blocks = [("point", 0.5, None)] * 2
    res = qp.solve(A, b, blocks, rotations=R)
    f = res.x[0].reshape(2, 3)
    assert res.ok[0]
    free = np.linalg.pinv(A[0]) @ b[0]
    assert abs(free[4]) > 0.5 * free[5]  # the even split breaks foot 2's cone
    assert np.isclose(np.hypot(f[1, 0], f[1, 1]), 0.5 * f[1, 2], rtol=1e-9)
    assert (np.hypot(f[:, 0], f[:, 1]) <= 0.5 * f[:, 2] * (1 + 1e-12)).all()
    ref = reference(A[0], b[0], R[0], blocks)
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
    assert (np.linalg.norm(res.x[:, :3], axis=1) < np.linalg.norm(plain.x[:, :3], axis=1)).all()
    for n in range(10):
        ref = reference(A[n], b[n], R[n], blocks, w=w)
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
    for n in range(20):
        ref = reference(A2[n], b2[n], R[n, [0, 3]], [blocks[0], blocks[3]])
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
