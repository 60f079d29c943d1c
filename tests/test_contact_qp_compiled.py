"""The compiled core's contact QP of rows of point and free contacts
(``_core.contact_qp_points``, the default of rnea.kernel.contact_qp.solve) against the
numpy reference (``compiled=False``, itself tested against a conic solver in
test_contact_qp.py): the same forces, objective and flags to rounding on random feasible
and infeasible rows, the same bits on 1 and 2 threads, empty input and a single row."""

from __future__ import annotations

import numpy as np
import pytest

from rnea.kernel import contact_qp as qp

MU = 0.7
FEET = np.array([[0.3, 0.2, -0.45], [0.3, -0.2, -0.45], [-0.3, 0.2, -0.45], [-0.3, -0.2, -0.45]])


def skew(v):
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def rotations(rng, shape, angle):
    a = rng.normal(size=(*shape, 3))
    a *= rng.uniform(0, angle, shape)[..., None] / np.linalg.norm(a, axis=-1, keepdims=True)
    th = np.linalg.norm(a, axis=-1)[..., None, None]
    K = skew(a / th[..., 0])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def rows(N, seed, disturb=0.0, free=False, mus=(MU,) * 4):
    """A (N, 6, m), b, R (N, k, 3, 3), blocks: four point feet (with ``free`` a fifth
    contact, a free wrench at the base), b from forces inside the exact cones (mu ``mus``)
    plus a disturbance of size ``disturb`` on half the rows."""
    rng = np.random.default_rng(seed)
    r = FEET + rng.normal(scale=0.04, size=(N, 4, 3))
    Rc = rotations(rng, (N, 4), 0.3)
    k = 5 if free else 4
    A = np.zeros((N, 6, 3 * 4 + 6 * free))
    for c in range(4):
        A[:, :3, 3 * c : 3 * c + 3] = skew(r[:, c])
        A[:, 3:, 3 * c : 3 * c + 3] = np.eye(3)
    fn = rng.uniform(0, 100, (N, 4))
    ang = rng.uniform(0, 2 * np.pi, (N, 4))
    ft = np.array(mus) * fn * np.sqrt(rng.uniform(0, 1, (N, 4)))
    f = np.einsum("ncij,ncj->nci", Rc, np.stack([ft * np.cos(ang), ft * np.sin(ang), fn], -1))
    b = np.einsum("nij,nj->ni", A[:, :, :12], f.reshape(N, 12))
    if free:
        A[:, :, 12:] = np.eye(6)
        b += rng.normal(scale=5.0, size=(N, 6))
    off = rng.uniform(size=N) < 0.5
    b[off] += disturb * rng.normal(size=(off.sum(), 6))
    R = np.concatenate([Rc, np.broadcast_to(np.eye(3), (N, k - 4, 3, 3))], axis=1)
    blocks = [("point", mu, None) for mu in mus] + [("free", 0.0, None)] * free
    return A, b, R, blocks


def both(A, b, R, blocks, **kw):
    return (
        qp.solve(A, b, blocks, rotations=R, compiled=False, **kw),
        qp.solve(A, b, blocks, rotations=R, **kw),
    )


def cone_gap(x, R, mus):
    """(N, 4) |f_t| - mu f_n of the feet's forces in their contact frames, over |x|."""
    f = np.einsum("ncji,ncj->nci", R[:, :4], x[:, :12].reshape(len(x), 4, 3))
    gap = np.hypot(f[..., 0], f[..., 1]) - np.array(mus) * f[..., 2]
    return gap / np.maximum(np.linalg.norm(x, axis=1), 1e-300)[:, None]


def agree(ref, got, rtol):
    scale = np.maximum(np.linalg.norm(ref.x, axis=1), 1e-300)
    assert (np.linalg.norm(got.x - ref.x, axis=1) / scale).max() <= rtol


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"free": True},
        {"mus": (0.7, 0.3, 1.2, 0.0)},
    ],
)
def test_feasible_rows_agree_with_numpy(kw):
    A, b, R, blocks = rows(600, seed=1, **kw)
    ref, got = both(A, b, R, blocks)
    assert ref.ok.all()
    np.testing.assert_array_equal(got.ok, ref.ok)
    agree(ref, got, 1e-10)
    # the objective, the base's equations, the exact cones (to rounding)
    np.testing.assert_allclose((got.x**2).sum(1), (ref.x**2).sum(1), rtol=1e-10)
    assert (np.linalg.norm(got.residual, axis=1) <= 1e-9 * np.linalg.norm(b, axis=1)).all()
    assert cone_gap(got.x, R, kw.get("mus", (MU,) * 4)).max() <= 1e-12


def test_infeasible_rows_agree_with_numpy():
    A, b, R, blocks = rows(400, seed=2, disturb=40.0)
    ref, got = both(A, b, R, blocks)
    assert 0.1 < (~ref.ok).mean() < 0.9  # both kinds of row
    np.testing.assert_array_equal(got.ok, ref.ok)
    agree(ref, got, 1e-10 if ref.ok.all() else 1e-8)
    feasible = ref.ok
    agree(ref._replace(x=ref.x[feasible]), got._replace(x=got.x[feasible]), 1e-10)
    # the least residual: the same to 1e-10 of it
    r0, r1 = (np.linalg.norm(r.residual[~feasible], axis=1) for r in (ref, got))
    np.testing.assert_allclose(r1, r0, rtol=1e-10)
    assert cone_gap(got.x, R, (MU,) * 4).max() <= 1e-12


def test_active_sets_and_weights_agree_with_numpy():
    A, b, R, blocks = rows(300, seed=3, disturb=5.0)
    rng = np.random.default_rng(4)
    active = rng.uniform(size=(300, 4)) < 0.8
    w = np.repeat(rng.uniform(0.5, 2.0, 4), 3)  # one weight per foot
    ref, got = both(A, b, R, blocks, active=active, weights=w)
    np.testing.assert_array_equal(got.ok, ref.ok)
    agree(ref._replace(x=ref.x[ref.ok]), got._replace(x=got.x[ref.ok]), 1e-10)
    off = np.repeat(~active, 3, axis=1)
    assert (got.x[off] == 0).all()


def test_threads_give_the_same_bits():
    A, b, R, blocks = rows(3000, seed=5, disturb=20.0)
    one = qp.solve(A, b, blocks, rotations=R, threads=1)
    two = qp.solve(A, b, blocks, rotations=R, threads=2)
    np.testing.assert_array_equal(one.x, two.x)
    np.testing.assert_array_equal(one.ok, two.ok)


def test_empty_input_and_one_row():
    A, b, R, blocks = rows(3, seed=6, disturb=40.0)
    empty = qp.solve(A[:0], b[:0], blocks, rotations=R[:0])
    assert empty.x.shape == (0, 12)
    assert empty.ok.shape == (0,)
    # the core itself on no rows
    cones = [qp._Cone(np.arange(3 * c, 3 * c + 3), R[:0, c], MU, "point") for c in range(4)]
    u, ok = qp._points_core(A[:0], b[:0], cones, 1e-9, 2)
    assert u.shape == (0, 12)
    assert ok.shape == (0,)
    for n in range(3):
        ref, got = both(A[n : n + 1], b[n : n + 1], R[n : n + 1], blocks)
        np.testing.assert_array_equal(got.ok, ref.ok)
        agree(ref, got, 1e-10 if ref.ok[0] else 1e-8)


def test_the_default_is_the_compiled_core(monkeypatch):
    A, b, R, blocks = rows(20, seed=7)

    def numpy_path(*args):
        raise AssertionError("the numpy path ran")

    monkeypatch.setattr(qp, "_points", numpy_path)
    assert qp.solve(A, b, blocks, rotations=R).ok.all()
    with pytest.raises(AssertionError, match="numpy path"):
        qp.solve(A, b, blocks, rotations=R, compiled=False)
