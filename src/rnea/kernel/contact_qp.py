"""The per-row contact QP: the smallest contact wrenches that supply a floating base's six
equations inside the contacts' friction and centre-of-pressure cones.

Per row, with x the stacked wrenches of the k contacts (columns per contact: 3 for a
``point`` contact, its force f; 6 for a ``surface`` or ``free`` contact, (m, f), the moment
about the contact point; all in {0}'s axes):

    minimise  sum_j w_j x_j^2   subject to   A x = b,   x in K,   x_c = 0 for inactive c

K is the product of the contacts' cones, each in its contact frame (the frame's rotation R
in {0} per row; the normal n is R's third column, the tangents its first two):

* ``point``: the friction pyramid |f_t1| <= mu f_n, |f_t2| <= mu f_n (so f_n >= 0), with
  f_t1, f_t2, f_n the force's components along R's columns. Four sides that circumscribe
  the exact cone |f_t| <= mu f_n: a force inside the exact cone (or MuJoCo's pyramidal
  cone |f_t1| + |f_t2| <= mu f_n) is always accepted, so a physically valid row is never
  flagged; a tangential force up to sqrt(2) mu f_n along a diagonal is accepted too.
* ``surface``: the contact wrench cone of a rectangular sole [x0, x1] x [y0, y1] in the
  contact frame's x-y plane (coordinates from the contact point), Caron, Pham and Nakamura,
  "Stability of surface contacts for humanoid robots: closed-form formulae of the Contact
  Wrench Cone for rectangular support areas", ICRA 2015: the wrenches of forces at the four
  corners, each in the friction pyramid above. In the sole's centre c, with half sides
  X = (x1 - x0)/2, Y = (y1 - y0)/2 and the moment tau about c in the contact frame, its 16
  faces are |f_x| <= mu f_z, |f_y| <= mu f_z; |tau_x| <= Y f_z, |tau_y| <= X f_z (the centre
  of pressure inside the rectangle); and the yaw bound
      tau_min <= tau_z <= tau_max,
      tau_min = -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|,
      tau_max = +mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|.
* ``free``: no constraint (a 6-D wrench).

A row is feasible when b is in A K, the image of the cones: it gets the exact minimiser
(A x = b to rounding). An infeasible row (ok False) gets the wrenches inside the cones that
minimise ||A x - b||^2 + eps sum_j w_j x_j^2, eps = 1e-8 tr(A W^-1 A^T) / m (so the
residual is the least the cones allow, to about 1e-8 of its scale).

The solver is vectorised over the rows in numpy: with u = W^(1/2) x, the minimum-norm
solution u0 of A W^(-1/2) u = b; the rows whose u0 lies in the cones are done (the common
case); for the others the least-distance problem min ||u - u0|| over the null space of A
inside the cones is solved as a non-negative least squares problem (Lawson and Hanson,
"Solving Least Squares Problems", 1974, ch. 23) by Lawson and Hanson's active-set method,
run on all those rows at once with masks (batched normal equations of at most p x p, p the
number of cone faces of the row's active contacts; the faces u0 violates are its first
guess of the active set). The method is exact and finite (no iteration tolerance; a cap of
4 p + 10 passes guards against rounding cycles), and a row it reports infeasible is solved
again for the least residual, over the cones' edges (generators) as a non-negative least
squares problem, so its wrenches are inside the cones exactly. docs/contacts.md ("Contact
solver") compares it with per-row QP libraries.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from numbers import Real
from typing import NamedTuple

import numpy as np

from .. import threads as _threads
from ..errors import RneaError

#: The contact kinds and the columns each owns in x.
SIZES = {"point": 3, "surface": 6, "free": 6}

#: Rows a thread solves at a time (bounded scratch memory).
CHUNK = 4096


class Block(NamedTuple):
    """One contact's model: ``kind`` ("point", "surface", "free"), friction coefficient
    ``mu`` (point, surface) and ``sole`` (x0, x1, y0, y1) in metres (surface)."""

    kind: str
    mu: float = 0.7
    sole: tuple[float, float, float, float] | None = None


class QPResult(NamedTuple):
    """x (N, m) the contacts' wrenches (per contact: f, or (m, f)) in {0}'s axes; ok (N,)
    True where A x = b was met inside the cones; residual (N, 6) b - A x."""

    x: np.ndarray
    ok: np.ndarray
    residual: np.ndarray


def block(spec) -> Block:
    """A :class:`Block` from a (kind, mu, sole) tuple or an object with those attributes,
    checked (one-line :class:`RneaError`)."""
    if isinstance(spec, tuple):  # a Block too
        kind = spec[0] if spec else None
        mu = spec[1] if len(spec) > 1 else 0.7
        sole = spec[2] if len(spec) > 2 else None
    else:
        kind, mu, sole = spec.kind, getattr(spec, "mu", 0.7), getattr(spec, "sole", None)
    if kind not in SIZES:
        raise RneaError(f"contact kind must be one of {', '.join(SIZES)}, got {kind!r}")
    if kind == "free":
        return Block("free", float(mu) if isinstance(mu, Real) else 0.7, None)
    if not isinstance(mu, Real) or not np.isfinite(float(mu)) or mu < 0:
        raise RneaError(f"friction coefficient mu must be a number >= 0, got {mu!r}")
    if kind == "surface":
        s = np.asarray(sole if sole is not None else (), dtype=float).ravel()
        if s.size != 4 or not np.all(np.isfinite(s)) or s[1] < s[0] or s[3] < s[2]:
            raise RneaError(
                "a surface contact's sole must be x0,x1,y0,y1 with x0 <= x1, y0 <= y1, "
                f"got {sole!r}"
            )
        x0, x1, y0, y1 = (float(v) for v in s)
        return Block("surface", float(mu), (x0, x1, y0, y1))
    return Block("point", float(mu), None)


def columns(blocks) -> list[slice]:
    """The columns of x each contact owns, in order."""
    out, start = [], 0
    for b in blocks:
        size = SIZES[block(b).kind]
        out.append(slice(start, start + size))
        start += size
    return out


def point_faces(mu: float) -> np.ndarray:
    """(p, 3) F with F f_l <= 0 the friction pyramid, f_l the force in the contact frame
    (f_n >= 0 is one more face when mu = 0, which the four sides then do not imply)."""
    F = [[1.0, 0.0, -mu], [-1.0, 0.0, -mu], [0.0, 1.0, -mu], [0.0, -1.0, -mu]]
    if mu == 0:
        F.append([0.0, 0.0, -1.0])
    return np.array(F)


def surface_faces(mu: float, sole) -> np.ndarray:
    """(17, 6) F with F (m_l, f_l) <= 0 the rectangle's contact wrench cone (Caron et al.
    2015, and f_n >= 0); (m_l, f_l) the wrench in the contact frame, m_l about the contact
    point, the sole's coordinates from it."""
    x0, x1, y0, y1 = sole
    X, Y = (x1 - x0) / 2, (y1 - y0) / 2
    c = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
    s = mu * (X + Y)
    # Columns: f_x, f_y, f_z, tau_x, tau_y, tau_z (tau about the sole's centre).
    C = np.array(
        [
            [-1, 0, -mu, 0, 0, 0],
            [1, 0, -mu, 0, 0, 0],
            [0, -1, -mu, 0, 0, 0],
            [0, 1, -mu, 0, 0, 0],
            [0, 0, -Y, -1, 0, 0],
            [0, 0, -Y, 1, 0, 0],
            [0, 0, -X, 0, -1, 0],
            [0, 0, -X, 0, 1, 0],
            [-Y, -X, -s, mu, mu, -1],
            [-Y, X, -s, mu, -mu, -1],
            [Y, -X, -s, -mu, mu, -1],
            [Y, X, -s, -mu, -mu, -1],
            [Y, X, -s, mu, mu, 1],
            [Y, -X, -s, mu, -mu, 1],
            [-Y, X, -s, -mu, mu, 1],
            [-Y, -X, -s, -mu, -mu, 1],
            [0, 0, -1, 0, 0, 0],
        ],
        dtype=float,
    )
    Cf, Ct = C[:, :3], C[:, 3:]
    # tau = m_l - c x f_l
    return np.hstack([Ct, Cf - Ct @ _skew(c)])


def surface_generators(mu: float, sole) -> np.ndarray:
    """(6, 16) the rectangle's cone as the wrenches (m_l, f_l) of the friction pyramid's
    edges (+-mu, +-mu, 1) at its four corners: the cone's span form, which
    :func:`surface_faces` describes by its faces."""
    x0, x1, y0, y1 = sole
    out = []
    for px, py in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        for ex, ey in ((mu, mu), (mu, -mu), (-mu, mu), (-mu, -mu)):
            f = np.array([ex, ey, 1.0])
            out.append(np.concatenate([np.cross([px, py, 0.0], f), f]))
    return np.array(out).T


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]], dtype=float)


def _per_contact(blocks, rotations, point, surface, free):
    """The checked blocks, their columns, m, the rotations as an array, and per contact
    point(mu), surface(mu, sole) or ``free`` by its kind."""
    blocks = [block(b) for b in blocks]
    cols = columns(blocks)
    local = [
        point(b.mu) if b.kind == "point" else surface(b.mu, b.sole) if b.kind == "surface" else free
        for b in blocks
    ]
    return blocks, cols, cols[-1].stop if cols else 0, np.asarray(rotations, dtype=float), local


def face_matrix(blocks, rotations) -> tuple[np.ndarray, list[slice]]:
    """(N, p, m) G with G x <= 0 the cones of all contacts in {0}'s axes, rotations (N, k, 3,
    3) each contact frame's axes in {0}; and the faces (rows of G) each contact owns."""
    blocks, cols, m, R, local = _per_contact(
        blocks, rotations, point_faces, surface_faces, np.zeros((0, 6))
    )
    N = R.shape[0]
    # Unit rows: the tolerance on a face is then a distance.
    local = [F / np.maximum(np.linalg.norm(F, axis=1, keepdims=True), 1e-300) for F in local]
    p = sum(len(F) for F in local)
    G = np.zeros((N, p, m))
    faces, start = [], 0
    for c, (F, col) in enumerate(zip(local, cols)):
        rows = slice(start, start + len(F))
        faces.append(rows)
        start += len(F)
        if not len(F):
            continue
        Rt = R[:, c].transpose(0, 2, 1)  # {0} -> contact frame
        if blocks[c].kind == "point":
            G[:, rows, col] = F @ Rt
        else:
            G[:, rows, col.start : col.start + 3] = F[:, :3] @ Rt
            G[:, rows, col.start + 3 : col.stop] = F[:, 3:] @ Rt
    return G, faces


def point_generators(mu: float) -> np.ndarray:
    """(3, 4) the friction pyramid's edges (+-mu, +-mu, 1) in the contact frame (one edge,
    the normal, when mu = 0): the span form of :func:`point_faces`."""
    if mu == 0:
        return np.array([[0.0], [0.0], [1.0]])
    return np.array([[mu, mu, -mu, -mu], [mu, -mu, mu, -mu], [1.0, 1.0, 1.0, 1.0]])


def generator_matrix(blocks, rotations) -> np.ndarray:
    """(N, m, g) V with the cones = {V lam : lam >= 0} in {0}'s axes (a free contact's
    columns: +-e_i), rotations (N, k, 3, 3) as :func:`face_matrix`."""
    blocks, cols, m, R, local = _per_contact(
        blocks, rotations, point_generators, surface_generators, np.hstack([np.eye(6), -np.eye(6)])
    )
    N = R.shape[0]
    V = np.zeros((N, m, sum(L.shape[1] for L in local)))
    start = 0
    for c, (L, col) in enumerate(zip(local, cols)):
        g = slice(start, start + L.shape[1])
        start += L.shape[1]
        if blocks[c].kind == "free":
            V[:, col, g] = L
        elif blocks[c].kind == "point":
            V[:, col, g] = R[:, c] @ L
        else:
            V[:, col.start : col.start + 3, g] = R[:, c] @ L[:3]
            V[:, col.start + 3 : col.stop, g] = R[:, c] @ L[3:]
    return V


def solve(
    A,
    b,
    blocks,
    weights=None,
    active=None,
    *,
    rotations=None,
    threads: int | None = None,
    tol: float = 1e-9,
) -> QPResult:
    """The smallest contact wrenches per row that meet the base's equations inside the cones.

    Args:
        A: (N, 6, m) the base's equations in the wrenches x (the contacts' columns in order).
        b: (N, 6) what the contacts must supply.
        blocks: k contact models, each a :class:`Block`, a (kind, mu, sole) tuple or an
            object with ``kind``, ``mu``, ``sole``; columns 3 (point) or 6 (surface, free).
        weights: (m,) positive column weights w (default 1): minimise sum w_j x_j^2, so a
            contact with larger weights carries less.
        active: (N, k) bool, the contacts in contact per row (default all); an inactive
            contact's columns are 0.
        rotations: (N, k, 3, 3) each contact frame's axes in {0} (columns: tangents, then
            the normal); needed when a contact is a point or surface.
        threads: threads over blocks of rows (default rnea's thread setting).
        tol: a row is ok when ||A x - b|| <= tol ||b|| and every cone face holds to tol.

    Returns:
        :class:`QPResult` (x (N, m), ok (N,), residual (N, 6) = b - A x); a row with
        non-finite input gets NaN wrenches and ok False.
    """
    blocks = [block(s) for s in blocks]
    k = len(blocks)
    cols = columns(blocks)
    m = cols[-1].stop if cols else 0
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    if A.ndim != 3 or A.shape[1:] != (6, m) or b.shape != (A.shape[0], 6):
        raise RneaError(
            f"A must be (N, 6, {m}) and b (N, 6) for these contacts, got A {A.shape}, b {b.shape}"
        )
    N = A.shape[0]
    w = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (m,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise RneaError(f"weights must be ({m},) positive numbers, got {np.shape(weights)}")
    act = np.ones((N, k), bool) if active is None else np.asarray(active, dtype=bool)
    if act.shape != (N, k):
        raise RneaError(f"active must be (N, k) = ({N}, {k}), got {act.shape}")
    if any(bl.kind != "free" for bl in blocks):
        if rotations is None:
            raise RneaError("point and surface contacts need each contact frame's rotation")
        R = np.asarray(rotations, dtype=float)
        if R.shape != (N, k, 3, 3):
            raise RneaError(f"rotations must be ({N}, {k}, 3, 3), got {R.shape}")
    else:
        R = np.broadcast_to(np.eye(3), (N, k, 3, 3))
    x = np.zeros((N, m))
    ok = np.zeros(N, bool)
    spans = [(s, min(s + CHUNK, N)) for s in range(0, N, CHUNK)]

    def run(span):
        lo, hi = span
        x[lo:hi], ok[lo:hi] = _chunk(A[lo:hi], b[lo:hi], blocks, cols, w, act[lo:hi], R[lo:hi], tol)

    workers = min(_threads.worker_count(threads), len(spans))
    if workers > 1:
        with ThreadPoolExecutor(workers) as pool:
            list(pool.map(run, spans))
    else:
        for span in spans:
            run(span)
    residual = b - np.einsum("nij,nj->ni", A, x)
    return QPResult(x, ok, residual)


def _chunk(A, b, blocks, cols, w, act, R, tol):
    """x, ok of a block of rows: the rows grouped by their set of active contacts."""
    N, _, m = A.shape
    k = len(blocks)
    x = np.full((N, m), np.nan)
    ok = np.zeros(N, bool)
    finite = np.isfinite(A).all(axis=(1, 2)) & np.isfinite(b).all(axis=1)
    finite &= np.isfinite(R).all(axis=(1, 2, 3))
    G, faces = face_matrix(blocks, R) if k else (np.zeros((N, 0, m)), [])
    code = (act.astype(np.int64) << np.arange(k, dtype=np.int64)).sum(axis=1)
    code[~finite] = -1
    uniform = bool(len(code)) and (code == code[0]).all()
    for pattern in [code[0]] if uniform else np.unique(code):
        if pattern < 0:
            continue
        rows = slice(None) if uniform else np.flatnonzero(code == pattern)
        on = [c for c in range(k) if pattern >> c & 1]
        if not on:
            x[rows] = 0.0
            ok[rows] = np.linalg.norm(b[rows], axis=1) == 0
            continue
        ci = np.concatenate([np.arange(cols[c].start, cols[c].stop) for c in on])
        fi = np.concatenate([np.arange(faces[c].start, faces[c].stop) for c in on])
        d = 1 / np.sqrt(w[ci])
        every = len(on) == k
        Aw = A[rows] if every else A[rows][:, :, ci]
        Gw = G[rows] if every else G[rows][:, fi][:, :, ci]
        if (d != 1).any():
            Aw, Gw = Aw * d, Gw * d
        Rg = R[rows]

        def spans(sub, Rg=Rg, on=on, d=d):
            # the cones' generators of the rows sub, in the weighted variables u = x / d
            V = generator_matrix([blocks[c] for c in on], Rg[sub][:, on])
            return V / d[:, None]

        u, ok[rows] = _rows(Aw, b[rows], Gw, spans, tol)
        if every:
            x[rows] = u * d
        else:
            x[rows] = 0.0
            x[np.arange(N)[rows][:, None], ci] = u * d
    return x, ok


def _rows(Aw, b, Gw, spans, tol):
    """min ||u|| s.t. Aw u = b, Gw u <= 0 per row (the least residual where infeasible;
    spans(rows) the cones' generators of those rows, (n, m, g))."""
    n, _, m = Aw.shape
    p = Gw.shape[1]
    gram = Aw @ Aw.transpose(0, 2, 1)
    tr = np.trace(gram, axis1=1, axis2=2)
    # A tiny Tikhonov term keeps the solve defined when the contacts cannot produce some
    # base direction (two point feet: no moment about the line through them); then
    # Aw^T (gram + delta)^-1 Aw is still the projector onto the reachable directions.
    delta = 1e-13 * np.where(tr > 0, tr, 1.0)
    idx = np.arange(6)
    gram[:, idx, idx] += delta[:, None]
    u = np.einsum("nji,nj->ni", Aw, np.linalg.solve(gram, b[:, :, None])[:, :, 0])
    bnorm = np.linalg.norm(b, axis=1)
    consistent = np.linalg.norm(np.einsum("nij,nj->ni", Aw, u) - b, axis=1) <= tol * bnorm
    if p:
        viol = np.einsum("npj,nj->np", Gw, u)
        inside = viol.max(axis=1) <= tol * np.linalg.norm(u, axis=1)
    else:
        inside = np.ones(n, bool)
    ok = consistent & inside
    todo = np.flatnonzero(consistent & ~inside)
    if len(todo):
        At = Aw[todo]
        PN = np.eye(m) - np.einsum("nji,njk->nik", At, np.linalg.solve(gram[todo], At))
        E = -Gw[todo] @ PN
        h = viol[todo]
        t, feasible = _ldp(E, h)
        un = u[todo] + np.einsum("nij,nj->ni", PN, t)
        good = feasible & _holds(Aw[todo], b[todo], Gw[todo], un, tol)
        u[todo[good]] = un[good]
        ok[todo[good]] = True
    rest = np.flatnonzero(~ok)
    if len(rest):
        u[rest] = _least_residual(Aw[rest], b[rest], spans(rest), tr[rest])
        ok[rest] = _holds(Aw[rest], b[rest], Gw[rest], u[rest], tol)
    return u, ok


def _holds(Aw, b, Gw, u, tol):
    """The rows where u meets the equations and the cones to tol."""
    r = np.linalg.norm(np.einsum("nij,nj->ni", Aw, u) - b, axis=1)
    good = r <= tol * np.linalg.norm(b, axis=1)
    if Gw.shape[1]:
        good &= (np.einsum("npj,nj->np", Gw, u) <= tol * np.linalg.norm(u, axis=1)[:, None]).all(1)
    return good


def _least_residual(Aw, b, V, tr):
    """argmin ||Aw u - b||^2 + eps ||u||^2 over u = V lam, lam >= 0 (eps = 1e-8 tr / m):
    a non-negative least squares problem in the generators' weights, so u is in the cones
    exactly (a sum of their edges)."""
    m = Aw.shape[2]
    eps = 1e-8 * np.where(tr > 0, tr, 1.0) / m
    V = V / np.maximum(np.linalg.norm(V, axis=1, keepdims=True), 1e-300)
    AV = Aw @ V
    Q = AV.transpose(0, 2, 1) @ AV + eps[:, None, None] * (V.transpose(0, 2, 1) @ V)
    c = np.einsum("nji,nj->ni", AV, b)
    qs = np.maximum(np.einsum("nii->ni", Q).max(axis=1), 1e-300)
    alpha = np.abs(c).max(axis=1) / qs
    alpha = np.where(alpha > 0, alpha, 1.0)
    lam = _nnls(Q / qs[:, None, None], c / (alpha * qs)[:, None], 4 * V.shape[2] + 10)
    return np.einsum("nij,nj->ni", V, lam * alpha[:, None])


def _ldp(E, h, maxit=None):
    """min ||t|| s.t. E t >= h per row (E (n, p, r), h (n, p)): t (n, r) and feasible (n,).

    Lawson and Hanson's reduction: the non-negative least squares problem
    min ||M v - e||, v >= 0, with M = [E^T; h^T] and e = (0, ..., 0, 1); then
    t = E^T v / (1 - h.v), and the constraints have no solution when M v = e.
    """
    p = E.shape[1]
    norms = np.sqrt(np.einsum("npr,npr->np", E, E))
    # A face whose row is rounding (the null space cannot move it) is a row of zeros: it
    # holds (h <= 0) or makes the row infeasible (h > 0).
    zero = norms <= 1e-12 * norms.max(axis=1, keepdims=True)
    scale = 1 / np.where(zero, 1.0, norms)
    E = E * np.where(zero, 0.0, scale)[:, :, None]
    h = h * scale
    hs = h.max(axis=1)
    hs = np.where(hs > 0, hs, 1.0)  # the largest violation: 1
    h = h / hs[:, None]
    Q = E @ E.transpose(0, 2, 1) + h[:, :, None] * h[:, None, :]
    v = _nnls(Q, h, maxit or 4 * p + 10, start=h > 1e-12)
    Ev = np.einsum("npr,np->nr", E, v)
    denom = 1 - np.einsum("np,np->n", h, v)
    rnorm = np.sqrt(np.maximum(np.einsum("nr,nr->n", Ev, Ev) + denom**2, 0))
    feasible = (rnorm > 1e-8) & (denom > 0) & np.isfinite(v).all(axis=1)
    t = Ev / np.where(feasible, denom, 1.0)[:, None] * hs[:, None]
    return t, feasible


def _nnls(Q, c, maxit, start=None):
    """argmin_v>=0 of v^T Q v / 2 - c^T v per row, Q (n, p, p) = M^T M, c = M^T e:
    Lawson and Hanson's active-set method, one step per row and pass, the rows that have
    finished dropped from the later passes. ``start`` (n, p) bool: a first guess of the
    passive set (the violated faces), shrunk to where its least squares step is positive
    before the method proper starts from it (a valid start: v > 0 minimising on its set)."""
    n, p, _ = Q.shape
    out = np.zeros((n, p))
    idx = np.arange(n)
    v = np.zeros((n, p))
    P = np.zeros((n, p), bool) if start is None else start.copy()
    warm = P.any(axis=1)
    add = ~warm  # the last least-squares step was accepted: try to add a face
    banned = np.zeros((n, p), bool)
    diag = np.arange(p)
    for _ in range(maxit):
        if not len(idx):
            break
        # Outer step: the face with the largest gradient enters the passive set.
        grad = c - np.einsum("nij,nj->ni", Q, v)
        cand = np.where(~P & ~banned & (grad > 1e-10), grad, -np.inf)
        j = cand.argmax(axis=1)
        has = cand[np.arange(len(idx)), j] > -np.inf
        finished = add & ~has
        if finished.any():
            out[idx[finished]] = v[finished]
            keep = ~finished
            idx, v, P, banned, add, warm, Q, c, j, has = (
                a[keep] for a in (idx, v, P, banned, add, warm, Q, c, j, has)
            )
            if not len(idx):
                break
        grow = add & has
        P[grow, j[grow]] = True
        newj = np.where(grow, j, -1)
        # The least squares step on the passive set. A ridge of 1e-13 keeps it defined
        # when rounding lets in a face whose column depends on the passive ones.
        K = np.where(P[:, :, None] & P[:, None, :], Q, 0.0)
        K[:, diag, diag] += np.where(P, 1e-13, 1.0)
        z = np.linalg.solve(K, np.where(P, c, 0.0)[:, :, None])[:, :, 0]
        z = np.where(P, z, 0.0)
        bad = P & (z <= 0)
        accept = ~bad.any(axis=1)
        v[accept] = z[accept]
        rj = np.flatnonzero(~accept & ~warm)
        if len(rj):
            vb, zb, badb, Pb = v[rj], z[rj], bad[rj], P[rj]
            ratio = np.where(badb, vb / np.where(badb, vb - zb, 1.0), np.inf)
            alpha = ratio.min(axis=1)
            vb = vb + alpha[:, None] * (zb - vb)
            drop = Pb & ((vb <= 1e-15) | (badb & (ratio <= alpha[:, None])))
            vb[drop] = 0.0
            P[rj] = Pb & ~drop
            v[rj] = vb
            # A face that entered and cannot stay (rounding) is not tried again until the
            # next accepted step.
            nj = newj[rj]
            stuck = (nj >= 0) & (alpha <= 0)
            banned[rj[stuck], nj[stuck]] = True
        rw = np.flatnonzero(~accept & warm)
        if len(rw):  # the first guess shrinks; v stays 0
            P[rw] &= z[rw] > 0
        banned[accept] = False
        warm &= ~accept
        add = accept
    out[idx] = v
    return out
