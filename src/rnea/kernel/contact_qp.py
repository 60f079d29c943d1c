"""The per-row contact QP: the smallest contact wrenches that supply a floating base's six
equations inside the contacts' friction and centre-of-pressure cones.

Per row, with x the stacked wrenches of the k contacts (columns per contact: 3 for a
``point`` contact, its force f; 6 for a ``surface`` or ``free`` contact, (m, f), the moment
about the contact point; all in {0}'s axes):

    minimise  sum_j w_j x_j^2   subject to   A x = b,   x in K,   x_c = 0 for inactive c

K is the product of the contacts' cones, each in its contact frame (the frame's rotation R
in {0} per row; the normal n is R's third column, the tangents its first two):

* ``point``: the exact (circular) friction cone |f_t| <= mu f_n, f_t = (f_t1, f_t2) and f_n
  the force's components along R's columns.
* ``surface``: a rectangular sole [x0, x1] x [y0, y1] in the contact frame's x-y plane
  (coordinates from the contact point): the contact wrench cone (CWC) of Caron, Pham and
  Nakamura, "Stability of surface contacts for humanoid robots: closed-form formulae of the
  Contact Wrench Cone for rectangular support areas", ICRA 2015 (the wrenches of forces at
  the four corners, each in the friction pyramid |f_x|, |f_y| <= mu f_z), with the net
  force also in the exact cone |f_t| <= mu f_n. In the sole's centre c, with half sides
  X = (x1 - x0)/2, Y = (y1 - y0)/2 and the moment tau about c in the contact frame, the CWC's
  16 faces are |f_x| <= mu f_z, |f_y| <= mu f_z; |tau_x| <= Y f_z, |tau_y| <= X f_z (the
  centre of pressure inside the rectangle); and the yaw bound
      tau_min <= tau_z <= tau_max,
      tau_min = -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|,
      tau_max = +mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|.
  Every wrench of forces on the sole inside their exact cones meets both (the pyramid
  circumscribes the cone, and a sum of forces in a cone is in it); the yaw bound is the
  pyramid's, pure yaw up to mu (X + Y) f_z where exact cones at the corners give
  mu sqrt(X^2 + Y^2) f_z.
* ``free``: no constraint (a 6-D wrench).

A row is feasible when b is in A K: it gets the minimiser (A x = b to rounding). An
infeasible row (ok False) gets wrenches inside the cones of the least ||A x - b||.

Rows of point and free contacts only (a quadruped's) are solved on the dual: with
u = W^(1/2) x, the minimum-norm solution u0 = A_w^T lam0 of A_w u = b is the answer where it
is inside the cones; elsewhere a semismooth Newton method maximises the concave dual
lam.b - |Pi_K(A_w^T lam)|^2 / 2 over the six multipliers lam of the base's equations (Pi_K
the projection onto the cones, closed form per cone, so u = Pi_K(A_w^T lam) is inside them
by construction), a 6 x 6 system per row and step, on all those rows at once. A row whose
Newton iteration does not meet A x = b is infeasible: proximal steps
u_k+1 = argmin_{u in K} |A_w u - b|^2 + eps |u - u_k|^2 (the same Newton method with
eps > 0) give its least residual. The compiled core (``_core/contact_qp.cpp``) takes these
rows by default, the same steps row by row in a thread's scratch; ``compiled=False`` runs
this numpy code, its tested reference.

Rows with a sole: where the minimum-norm solution is outside the cones, the least-distance
problem min ||u - u0|| over the null space of A inside the cones' faces is solved as a
non-negative least-squares problem (Lawson and Hanson, "Solving Least Squares Problems",
1974, ch. 23) by their active-set method, on all those rows at once with masks; the exact
cones (points', soles' net forces) by outer approximation: each round adds the tangent
plane of each cone the solution leaves, at the force's azimuth, and solves again from the
last active set; what is left after the rounds (<= 1e-10 of |x|) is projected onto the
cone and A x = b restored by the least change. An infeasible row gets the least residual
over the cones' rays (non-negative weights of forces on the exact cones at a sole's
corners and of a point's, rays added where the gradient asks for one: wrenches inside the
sole's model). docs/contacts.md ("Contact solver") compares the
methods with per-row QP and SOCP libraries.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from numbers import Real
from typing import NamedTuple

import numpy as np

from .. import threads as _threads
from ..errors import RneaError
from . import _core

#: The contact kinds and the columns each owns in x.
SIZES = {"point": 3, "surface": 6, "free": 6}

#: Rows a thread solves at a time (bounded scratch memory), and rows with a sole at a time
#: within them (their face matrices stay in cache).
CHUNK = 32768
SOLE_CHUNK = 4096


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
    """(p, 3) F with F f_l <= 0 the friction pyramid that circumscribes the exact cone, f_l
    the force in the contact frame (f_n >= 0 is one more face when mu = 0, which the four
    sides then do not imply): the first outer approximation of the rows with a sole."""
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


def cone_rays(mu: float) -> np.ndarray:
    """(3, 8) rays on the exact friction cone |f_t| <= mu f_n in the contact frame, every 45
    degrees around the normal (the normal alone when mu = 0): an inscribed octagon."""
    if mu == 0:
        return np.array([[0.0], [0.0], [1.0]])
    a = np.arange(8) * np.pi / 4
    return np.stack([mu * np.cos(a), mu * np.sin(a), np.ones(8)])


def surface_rays(mu: float, sole) -> np.ndarray:
    """(6, 32) the wrenches (m_l, f_l) of :func:`cone_rays` at the sole's four corners:
    forces inside their exact cones, spanning part of the sole's model (its CWC with the
    net force in the exact cone)."""
    x0, x1, y0, y1 = sole
    rays = cone_rays(mu)
    out = []
    for px, py in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        out.append(np.vstack([np.cross([px, py, 0.0], rays.T).T, rays]))
    return np.hstack(out)


def generator_matrix(blocks, rotations, *, exact: bool = False) -> np.ndarray:
    """(N, m, g) V with the cones = {V lam : lam >= 0} in {0}'s axes (a free contact's
    columns: +-e_i), rotations (N, k, 3, 3) as :func:`face_matrix`; with ``exact`` rays on
    the exact cones instead of the pyramids' edges (:func:`cone_rays` for a point,
    :func:`surface_rays` at a sole's corners)."""
    blocks, cols, m, R, local = _per_contact(
        blocks,
        rotations,
        cone_rays if exact else point_generators,
        surface_rays if exact else surface_generators,
        np.hstack([np.eye(6), -np.eye(6)]),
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
    compiled: bool | None = None,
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
        tol: a row is ok when ||A x - b|| <= tol ||b|| and every cone face and exact cone
            holds to tol (of |x|). Point forces are inside their exact cones to rounding in
            rows of point and free contacts, to 1e-10 of |x| in rows with a sole (or with
            weights that differ within a point's columns).
        compiled: False: the rows of point and free contacts by the numpy code (the
            reference the compiled core is tested against); else by the compiled core
            (``_core.contact_qp_points``: the same algorithm row by row, the same results
            to rounding). Rows with a sole are solved in numpy either way.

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
    count = _threads.worker_count(threads)
    # without soles and with the compiled core, blocks of CHUNK rows in turn, each split
    # over the core's threads; else blocks of at most CHUNK rows, as many as a multiple of
    # the threads (even shares), on a pool of threads
    inner = None if compiled is False else 1
    if inner and all(bl.kind != "surface" for bl in blocks):
        inner, count = count, 1
    blocks_n = -(-N // CHUNK) if N else 0
    blocks_n = -(-blocks_n // count) * count if blocks_n > 1 else blocks_n
    size = -(-N // blocks_n) if blocks_n else CHUNK
    spans = [(s, min(s + size, N)) for s in range(0, N, size)]

    def run(span):
        lo, hi = span
        x[lo:hi], ok[lo:hi] = _chunk(
            A[lo:hi], b[lo:hi], blocks, cols, w, act[lo:hi], R[lo:hi], tol, inner
        )

    workers = min(count, len(spans))
    if workers > 1:
        with ThreadPoolExecutor(workers) as pool:
            list(pool.map(run, spans))
    else:
        for span in spans:
            run(span)
    residual = b - np.einsum("nij,nj->ni", A, x)
    return QPResult(x, ok, residual)


def _chunk(A, b, blocks, cols, w, act, R, tol, core=None):
    """x, ok of a block of rows: the rows grouped by their set of active contacts; those
    of point and free contacts by the compiled core on ``core`` threads (None: numpy)."""
    N, _, m = A.shape
    k = len(blocks)
    x = np.full((N, m), np.nan)
    ok = np.zeros(N, bool)
    finite = np.isfinite(A).all(axis=(1, 2)) & np.isfinite(b).all(axis=1)
    finite &= np.isfinite(R).all(axis=(1, 2, 3))
    code = (act.astype(np.int64) << np.arange(k, dtype=np.int64)).sum(axis=1)
    code[~finite] = -1
    uniform = bool(len(code)) and (code == code[0]).all()
    for pattern in [code[0]] if uniform else np.unique(code):
        if pattern < 0:
            continue
        rows = np.arange(N) if uniform else np.flatnonzero(code == pattern)
        on = [c for c in range(k) if pattern >> c & 1]
        if not on:
            x[rows] = 0.0
            ok[rows] = np.linalg.norm(b[rows], axis=1) == 0
            continue
        ci = np.concatenate([np.arange(cols[c].start, cols[c].stop) for c in on])
        d = 1 / np.sqrt(w[ci])
        points = all(blocks[c].kind != "surface" for c in on)
        # one weight per point contact: its cone is then the same in u
        points &= all(np.ptp(d[o : o + 3]) == 0 for o in _force_columns(blocks, on))
        # the rows with a sole in blocks that keep their face matrices in cache
        for lo in range(0, len(rows), len(rows) if points else SOLE_CHUNK):
            sub = rows[lo : lo + (len(rows) if points else SOLE_CHUNK)]
            whole = uniform and points and len(ci) == m and (d == 1).all()
            # every row and column, unweighted: A as it is (no copy)
            Aw = A if whole else A[sub][:, :, ci] * d
            Rg = R if whole else R[sub]
            # The exact friction cones by their force columns in u: a point's force, a
            # sole's net force.
            cones = [
                _Cone(np.arange(o, o + 3), Rg[:, c], blocks[c].mu, blocks[c].kind)
                for c, o in zip(
                    [c for c in on if blocks[c].kind != "free"], _force_columns(blocks, on)
                )
            ]
            if points and core:
                u, ok[sub] = _points_core(Aw, b[sub], cones, tol, core)
            elif points:
                u, ok[sub] = _points(Aw, b[sub], cones, tol)
            else:
                G, _faces = face_matrix([blocks[c] for c in on], Rg[:, on])
                Gw = G * d

                def spans(s, Rg=Rg, on=on, d=d):
                    # the cones' generators of the rows s, in the weighted variables u = x / d
                    V = generator_matrix([blocks[c] for c in on], Rg[s][:, on], exact=True)
                    return V / d[:, None]

                def rays(s, Rg=Rg, on=on):
                    return _rays(blocks, on, Rg[s])

                u, ok[sub] = _rows(Aw, b[sub], Gw, spans, rays, cones, d, tol)
            if whole:
                x = u
                continue
            x[sub] = 0.0
            x[sub[:, None], ci] = u * d
    return x, ok


def _force_columns(blocks, on):
    """The first of the three force columns in u of each active point and sole."""
    out, o = [], 0
    for c in on:
        if blocks[c].kind == "point":
            out.append(o)
        elif blocks[c].kind == "surface":
            out.append(o + 3)
        o += SIZES[blocks[c].kind]
    return out


class _Cone(NamedTuple):
    """An exact friction cone of a pattern's rows: its force columns in u, the contact
    frames (n, 3, 3) in {0}, mu, and the contact's kind."""

    cols: np.ndarray
    R: np.ndarray
    mu: float
    kind: str


def _sub(cones, rows):
    """The cones of the rows ``rows``."""
    return [c._replace(R=c.R[rows]) for c in cones]


def _minimum_norm(Aw, b):
    """The minimum-norm solution u0 = Aw^T lam0 of Aw u = b per row: u0, lam0, the Gram
    matrix (with its tiny Tikhonov term), its trace."""
    gram = Aw @ Aw.transpose(0, 2, 1)
    tr = np.trace(gram, axis1=1, axis2=2)
    # A tiny Tikhonov term keeps the solve defined when the contacts cannot produce some
    # base direction (two point feet: no moment about the line through them); then
    # Aw^T (gram + delta)^-1 Aw is still the projector onto the reachable directions.
    delta = 1e-13 * np.where(tr > 0, tr, 1.0)
    idx = np.arange(6)
    gram[:, idx, idx] += delta[:, None]
    lam = np.linalg.solve(gram, b[:, :, None])[:, :, 0]
    return np.einsum("nji,nj->ni", Aw, lam), lam, gram, tr


#: Newton steps of the dual (then up to twice as many more while the gradient still halves
#: at each): the exact solve (3 to 8 on a quadruped's rows) and each proximal step of the
#: infeasible rows; and the proximal steps' eps (of tr(A_w A_w^T) / m).
NEWTON = 12
PROX_NEWTON = 15
PROX = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)


def _points(Aw, b, cones, tol):
    """min ||u|| s.t. Aw u = b, u in the exact cones (the least residual where
    infeasible), for rows of point and free contacts: u0 where it is inside the cones,
    else :func:`_dual`."""
    n, _, m = Aw.shape
    u, lam, _gram, tr = _minimum_norm(Aw, b)
    bn = np.linalg.norm(b, axis=1)
    ok = np.linalg.norm(np.einsum("nij,nj->ni", Aw, u) - b, axis=1) <= tol * bn
    if not cones:  # free contacts only: the least squares, u0
        return u, ok
    gap, _cut = _cone_gap(u, cones, np.ones(m), np.arange(n), cuts=False)
    todo = np.flatnonzero(gap.max(axis=1) > 0)
    ok[todo] = False
    if len(todo):
        u[todo], ok[todo], _ = _dual(
            Aw[todo], b[todo], lam[todo], _sub(cones, todo), 0.0, 0.1 * tol, NEWTON
        )
    rest = np.flatnonzero(~ok)
    if len(rest):
        # Proximal steps u_k+1 = argmin |Aw u - b|^2 + eps_k |u - u_k|^2 over the cones, eps_k
        # = PROX[k] tr / m: the first Newton solves are well conditioned, each later one
        # starts near its end, and the residual's error shrinks by about
        # eps_k / (eps_k + sigma^2) per step (sigma^2 the curvature along the cones' faces).
        scale = np.where(tr[rest] > 0, tr[rest], 1.0) / m
        sub = _sub(cones, rest)
        lr, ur, prev = lam[rest], np.zeros((len(rest), m)), None
        for f in PROX:
            if prev is not None:
                lr = lr * (prev / f)  # lam = residual / eps
            ur, _conv, lr = _dual(Aw[rest], b[rest], lr, sub, f * scale, 1e-10, PROX_NEWTON, ur)
            prev = f
        r = np.linalg.norm(np.einsum("nij,nj->ni", Aw[rest], ur) - b[rest], axis=1)
        # a row the proximal steps nearly explain is feasible, or at the edge of it: the
        # exact solve again, with more steps
        again = np.flatnonzero(r <= 1e-3 * bn[rest])
        if len(again):
            ra = rest[again]
            ua, conv, _ = _dual(Aw[ra], b[ra], lam[ra], _sub(cones, ra), 0.0, 0.1 * tol, 50)
            ur[again[conv]] = ua[conv]
        u[rest] = ur
        r = np.linalg.norm(np.einsum("nij,nj->ni", Aw[rest], ur) - b[rest], axis=1)
        ok[rest] = r <= tol * bn[rest]
    return u, ok


def _points_core(Aw, b, cones, tol, threads):
    """:func:`_points` by the compiled core, on ``threads`` threads."""
    n, _, m = Aw.shape
    if cones:
        R = np.ascontiguousarray(np.stack([c.R for c in cones], axis=1))
    else:
        R = np.zeros((n, 0, 3, 3))
    cols = np.array([c.cols[0] for c in cones], dtype=np.int32)
    mu = np.array([c.mu for c in cones], dtype=float)
    u = np.empty((n, m))
    ok = np.empty(n, np.uint8)
    _core.contact_qp_points(
        np.ascontiguousarray(Aw), np.ascontiguousarray(b), R, cols, mu, float(tol), NEWTON,
        PROX_NEWTON, np.array(PROX), u, ok, threads,
    )  # fmt: skip
    return u, ok.view(bool)


def _dual(Aw, b, lam, cones, eps, tol, maxit=50, center=None):
    """Semismooth Newton on the dual of min ||u||^2/2 + ||Aw u - b||^2/(2 eps) (eps 0: s.t.
    Aw u = b) over u in the exact cones (the other columns free), per row:

        max_lam  D(lam) = lam.b - ||Pi(Aw^T lam)||^2/2 - eps ||lam||^2/2,   u = Pi(Aw^T lam),

    Pi the projection onto the cones (closed form per second-order cone). D is concave with
    a piecewise smooth gradient b - Aw u - eps lam and generalised Hessian -(Aw J Aw^T +
    eps I), J the projection's Jacobian: a 6 x 6 Newton system per row, damped by a
    backtracking line search on D (and, for eps 0, a Levenberg term that vanishes with the
    gradient where J loses rank).

    lam (n, 6) the start; eps (n,) or 0; maxit steps for every row, then up to 2 maxit more
    for the rows whose gradient still halves per step. Returns u (n, m) (in the cones by
    construction), converged (n,) (||b - Aw u - eps lam|| <= tol ||b||) and lam.
    """
    n, _, m = Aw.shape
    q = len(cones)
    mu = np.array([c.mu for c in cones])
    mu2 = 1 + mu * mu
    free = np.ones(m, bool)
    for c in cones:
        free[c.cols] = False
    free = np.flatnonzero(free)
    # the base equations in the cones' local forces then the free columns: (n, 6, 3q + f)
    Bt = np.concatenate([Aw[:, :, c.cols] @ c.R for c in cones] + [Aw[:, :, free]], axis=2)
    BqT = Bt[:, :, : 3 * q].transpose(0, 2, 1).reshape(n, q, 3, 6).copy()
    Hf = Bt[:, :, 3 * q :] @ Bt[:, :, 3 * q :].transpose(0, 2, 1)
    eps = np.broadcast_to(np.asarray(eps, float), (n,))
    if center is None:
        c0 = np.zeros((n, Bt.shape[2]))
    else:
        c0 = np.concatenate(
            [np.einsum("nji,nj->ni", c.R, center[:, c.cols]) for c in cones] + [center[:, free]],
            axis=1,
        )
    tr = np.einsum("nij,nij->n", Bt, Bt)
    lev = 1e-12 * np.where(tr > 0, tr, 1.0)
    bn = np.maximum(np.linalg.norm(b, axis=1), 1e-300)
    i6 = np.arange(6)

    def project(rows, lam):
        """(z, |z_t|, s, inside, polar) of the cones' local forces z = B^T lam, and the
        projection p (cones' local forces, then the free columns)."""
        y = (lam[:, None, :] @ Bt[rows])[:, 0] + c0[rows]
        z = y[:, : 3 * q].reshape(-1, q, 3)
        t = np.hypot(z[..., 0], z[..., 1])
        zn = z[..., 2]
        inside = t <= mu * zn
        polar = mu * t <= -zn
        s = np.where(inside | polar, 0.0, (mu * t + zn) / mu2)
        k = np.where(inside, 1.0, mu * s / np.where(t > 0, t, 1.0))
        p = y.copy()
        pz = p[:, : 3 * q].reshape(-1, q, 3)
        pz[..., :2] *= k[..., None]
        pz[..., 2] = np.where(inside, zn, s)
        return z, t, s, inside, polar, p

    def value(rows, lam, p):
        """D and its gradient."""
        Au = (Bt[rows] @ p[:, :, None])[:, :, 0]
        e = eps[rows][:, None]
        D = np.einsum("ni,ni->n", lam, b[rows] - e * lam / 2) - np.einsum("ni,ni->n", p, p) / 2
        return D, b[rows] - Au - e * lam

    lam = np.array(lam, dtype=float)
    converged = np.zeros(n, bool)
    live = np.arange(n)
    z, t, s, inside, polar, p = project(live, lam)
    D, grad = value(live, lam, p)
    eye = np.eye(3)
    last = np.full(n, np.inf)
    for it in range(3 * maxit + 1):
        gn = np.linalg.norm(grad, axis=1)
        done = gn <= tol * bn[live]
        converged[live[done]] = True
        if it >= maxit:
            # past maxit only the rows still converging (the gradient at least halved by
            # the last step: near a solution Newton's steps shrink it much faster) go on
            done |= gn > 0.5 * last[live]
        last[live] = gn
        if it == 3 * maxit or done.all():
            break
        if done.any():
            keep = ~done
            live, D, grad, gn = live[keep], D[keep], grad[keep], gn[keep]
            z, t, s, inside, polar = z[keep], t[keep], s[keep], inside[keep], polar[keep]
        # J = Y Y^T per cone: I inside, 0 in the polar cone, on the boundary
        # a a^T / (1 + mu^2) + (mu s / |t|) e e^T, a = (mu th, 1) the boundary ray at the
        # azimuth th, e = (-th_y, th_x, 0) around it
        edge = ~inside & ~polar
        tt = np.where(t > 0, t, 1.0)
        th = z[..., :2] / tt[..., None]
        ca = np.where(edge, 1 / np.sqrt(mu2), 0.0)
        ce = np.sqrt(np.where(edge, mu * s / tt, 0.0))
        Y = eye * inside[..., None, None]
        Y[..., 0, 0] += mu * th[..., 0] * ca
        Y[..., 1, 0] += mu * th[..., 1] * ca
        Y[..., 2, 0] += ca
        Y[..., 0, 1] -= th[..., 1] * ce
        Y[..., 1, 1] += th[..., 0] * ce
        nl = len(live)
        X = (Y.transpose(0, 1, 3, 2) @ BqT[live]).reshape(nl, 3 * q, 6)  # (B Y)^T
        H = X.transpose(0, 2, 1) @ X + Hf[live]
        H[:, i6, i6] += np.where(eps[live] > 0, eps[live], lev[live] * (1 + 1e6 * gn / bn[live]))[
            :, None
        ]
        step = np.linalg.solve(H, grad[:, :, None])[:, :, 0]
        slope = np.einsum("ni,ni->n", grad, step)
        alpha = np.ones(nl)
        todo = np.arange(nl)
        for _ls in range(30):
            rows = live[todo]
            cand = lam[rows] + alpha[todo, None] * step[todo]
            cz, ct, cs, ci, cpo, cp = project(rows, cand)
            cD, cg = value(rows, cand, cp)
            # near the optimum D's increase is below its rounding: a step that halves the
            # gradient is taken too
            good = cD >= D[todo] + 1e-4 * alpha[todo] * slope[todo]
            good |= np.einsum("ni,ni->n", cg, cg) <= 0.25 * gn[todo] ** 2
            if good.all():
                lam[rows] = cand
                D[todo], grad[todo] = cD, cg
                z[todo], t[todo], s[todo], inside[todo], polar[todo] = cz, ct, cs, ci, cpo
                todo = todo[:0]
                break
            g = todo[good]
            lam[live[g]] = cand[good]
            D[g], grad[g] = cD[good], cg[good]
            z[g], t[g], s[g], inside[g], polar[g] = (
                cz[good],
                ct[good],
                cs[good],
                ci[good],
                cpo[good],
            )
            todo = todo[~good]
            # the maximum of the parabola through D(0), D'(0) and D(alpha), within [0.1, 0.5]
            at = alpha[todo]
            curv = (cD[~good] - D[todo] - at * slope[todo]) / at**2
            best = -slope[todo] / np.minimum(2 * curv, -1e-300)
            alpha[todo] = np.clip(best, 0.1 * at, 0.5 * at)
        if len(todo):  # stalled at rounding: these rows stop where they are
            keep = np.setdiff1d(np.arange(nl), todo)
            live, D, grad = live[keep], D[keep], grad[keep]
            z, t, s, inside, polar = z[keep], t[keep], s[keep], inside[keep], polar[keep]
            if not len(live):
                break
    *_, p = project(np.arange(n), lam)
    u = np.zeros((n, m))
    for j, c in enumerate(cones):
        u[:, c.cols] = np.einsum("nij,nj->ni", c.R, p[:, 3 * j : 3 * j + 3])
    u[:, free] = p[:, 3 * q :]
    return u, converged, lam


#: Outer-approximation rounds of the rows with a sole, and the exact cones' tolerance (of
#: the row's |x|) before a point force is projected onto its cone.
ROUNDS = 30
CONE_TOL = 1e-10


def _rows(Aw, b, Gw, spans, rays, cones, d, tol):
    """min ||u|| s.t. Aw u = b, Gw u <= 0 and the exact cones per row (the least residual
    where infeasible; spans(rows) the cones' generators of those rows, (n, m, g), on the
    exact cones rays(rows), :func:`_rays`)."""
    n, _, m = Aw.shape
    u, _lam, gram, tr = _minimum_norm(Aw, b)
    bn = np.linalg.norm(b, axis=1)
    consistent = np.linalg.norm(np.einsum("nij,nj->ni", Aw, u) - b, axis=1) <= tol * bn
    inside = _inside(u, Gw, cones, d, np.arange(n), tol)
    ok = consistent & inside
    todo = np.flatnonzero(consistent & ~inside)
    if len(todo):
        At = Aw[todo]
        PN = np.eye(m) - np.einsum("nji,njk->nik", At, np.linalg.solve(gram[todo], At))
        un, feasible = _refine(u[todo], PN, Gw[todo], cones, d, todo, tol)
        # the forces onto their exact cones, then the base's equations met again by the
        # least change (of the order of the cuts' CONE_TOL, well inside tol)
        un = _fit(un, cones, d, todo)
        r = b[todo] - np.einsum("nij,nj->ni", At, un)
        un += np.einsum("nji,nj->ni", At, np.linalg.solve(gram[todo], r[:, :, None])[:, :, 0])
        good = feasible & _holds(Aw[todo], b[todo], Gw[todo], un, tol)
        good &= _inside(un, Gw[todo], cones, d, todo, tol)
        u[todo[good]] = un[good]
        ok[todo[good]] = True
    rest = np.flatnonzero(~ok)
    if len(rest):
        ur = _least_residual(Aw[rest], b[rest], spans(rest), tr[rest], rays(rest), d)
        u[rest] = _fit(ur, cones, d, rest)
        ok[rest] = _holds(Aw[rest], b[rest], Gw[rest], u[rest], tol)
        ok[rest] &= _inside(u[rest], Gw[rest], cones, d, rest, tol)
    return u, ok


def _inside(u, Gw, cones, d, sub, tol):
    """The rows where u meets the faces and the exact cones to tol (of |u|, |x|)."""
    good = np.ones(len(u), bool)
    if Gw.shape[1]:
        good = np.einsum("npj,nj->np", Gw, u).max(axis=1) <= tol * np.linalg.norm(u, axis=1)
    if cones:
        good &= _cone_gap(u, cones, d, sub, cuts=False)[0].max(axis=1) <= tol
    return good


def _cone_gap(u, cones, d, sub, cuts=True):
    """(n, q) each exact cone's violation ||f_t|| - mu f_n over the row's ||x|| (x = d u),
    and (n, q, m) the unit faces in u of the cones' tangent planes along the forces'
    azimuths (the plane of the nearest boundary ray; f_n >= 0 where f_t = 0), or None
    without ``cuts``."""
    x = u * d
    scale = np.maximum(np.linalg.norm(x, axis=1), 1e-300)
    n, m = u.shape
    gap = np.zeros((n, len(cones)))
    cut = np.zeros((n, len(cones), m)) if cuts else None
    for j, cone in enumerate(cones):
        Rc = cone.R[sub]
        f = np.einsum("nji,nj->ni", Rc, x[:, cone.cols])
        ft = np.hypot(f[:, 0], f[:, 1])
        gap[:, j] = (ft - cone.mu * f[:, 2]) / scale
        if not cuts:
            continue
        side = ft > 0
        inv = 1 / np.where(side, ft, 1.0)
        nl = np.stack([f[:, 0] * inv, f[:, 1] * inv, np.where(side, -cone.mu, -1.0)], 1)
        face = np.einsum("nij,nj->ni", Rc, nl) * d[cone.cols]
        cut[:, j, cone.cols] = face / np.linalg.norm(face, axis=1, keepdims=True)
    return gap, cut


def _fit(u, cones, d, sub):
    """u with each point force that leaves its exact cone projected onto it, and each
    sole's net force that does its tangential part scaled onto it (the normal force kept),
    in x = d u: the last rounding of the outer approximation."""
    u = u.copy()
    for cone in cones:
        Rc = cone.R[sub]
        f = np.einsum("nji,nj->ni", Rc, u[:, cone.cols] * d[cone.cols])
        ft = np.hypot(f[:, 0], f[:, 1])
        out = np.flatnonzero(ft > cone.mu * f[:, 2])
        if not len(out):
            continue
        fo, to = f[out], ft[out]
        if cone.kind == "point":
            fn = np.maximum(cone.mu * to + fo[:, 2], 0.0) / (1 + cone.mu**2)
        else:
            fn = np.maximum(fo[:, 2], 0.0)
        s = cone.mu * fn / to
        fl = np.stack([fo[:, 0] * s, fo[:, 1] * s, fn], 1)
        u[out[:, None], cone.cols] = np.einsum("nij,nj->ni", Rc[out], fl) / d[cone.cols]
    return u


def _refine(ub, P, G, cones, d, sub, tol):
    """min ||t|| s.t. u = ub + P t meets the faces G u <= 0 and the exact cones, per row:
    least-distance problems over the faces and the cones' tangent planes at the forces'
    azimuths, each round adding the planes of the cones the last solution leaves (by more
    than CONE_TOL of |x|) and starting from its active faces; the planes of earlier rounds
    whose multiplier is zero leave. u (n, m) and feasible (n,)."""
    n = len(ub)
    u = ub.copy()
    feasible = np.ones(n, bool)
    live = np.arange(n)
    F, Pl, ul = G, P, ub
    p0 = G.shape[1]
    active = None  # the faces with a positive multiplier in the last solve
    for r in range(ROUNDS + 1):
        uw = u[live]
        scale = np.linalg.norm(uw, axis=1)
        need = np.einsum("npj,nj->np", F, uw).max(axis=1, initial=-np.inf) > tol * scale
        if cones:
            gap, cut = _cone_gap(uw, cones, d, sub[live])
            new = gap > CONE_TOL
            need |= new.any(axis=1)
        if r == ROUNDS or not need.any():
            break
        keep = np.flatnonzero(need)
        live, F, Pl, ul = live[keep], F[keep], Pl[keep], ul[keep]
        start = None if active is None else active[keep]
        if cones:
            new, cut = new[keep], cut[keep]
            if start is not None and F.shape[1] > p0:
                # the cuts of earlier rounds without a multiplier leave (the faces of the
                # cones' own polyhedra stay)
                held = start[:, p0:]
                kk = int(held.sum(axis=1).max())
                order = np.argsort(~held, axis=1, kind="stable")[:, :kk]
                kept = np.take_along_axis(held, order, 1)
                Fc = np.take_along_axis(F[:, p0:], order[:, :, None], 1) * kept[:, :, None]
                F = np.concatenate([F[:, :p0], Fc], axis=1)
                start = np.concatenate([start[:, :p0], kept], axis=1)
            cols = new.any(axis=0)
            F = np.concatenate([F, cut[:, cols] * new[:, cols, None]], axis=1)
            if start is not None:
                start = np.concatenate([start, new[:, cols]], axis=1)
        h = np.einsum("npj,nj->np", F, ul)
        E = -F @ Pl
        t, ok, v = _ldp(E, h, start=start)
        u[live[ok]] = ul[ok] + np.einsum("nij,nj->ni", Pl[ok], t[ok])
        feasible[live[~ok]] = False
        live, F, Pl, ul, active = live[ok], F[ok], Pl[ok], ul[ok], v[ok] > 0
        if not len(live):
            break
    return u, feasible


def _holds(Aw, b, Gw, u, tol):
    """The rows where u meets the equations and the cones to tol."""
    r = np.linalg.norm(np.einsum("nij,nj->ni", Aw, u) - b, axis=1)
    good = r <= tol * np.linalg.norm(b, axis=1)
    if Gw.shape[1]:
        good &= (np.einsum("npj,nj->np", Gw, u) <= tol * np.linalg.norm(u, axis=1)[:, None]).all(1)
    return good


def _least_residual(Aw, b, V, tr, rays=(), d=None):
    """argmin ||Aw u - b||^2 + eps ||u||^2 over u = V lam, lam >= 0 (eps = 1e-8 tr / m):
    a non-negative least squares problem in the generators' weights, so u is in their cone
    exactly. ``rays``: the exact cones V's columns are rays on (:class:`_Ray`, x = d u);
    where the solution's gradient finds a better ray on one of them (at the azimuth of
    -g_t), it joins V and the problem is solved again (column generation, the dual of the
    feasible rows' cuts), up to ROUNDS times, until none improves by 1e-9 of |g|."""
    n, _, m = Aw.shape
    eps = 1e-8 * np.where(tr > 0, tr, 1.0) / m
    d = np.ones(m) if d is None else d
    live = np.arange(n)
    u = np.zeros((n, m))
    for _ in range(ROUNDS + 1):
        V = V / np.maximum(np.linalg.norm(V, axis=1, keepdims=True), 1e-300)
        A_, b_ = Aw[live], b[live]
        AV = A_ @ V
        Q = AV.transpose(0, 2, 1) @ AV + eps[live, None, None] * (V.transpose(0, 2, 1) @ V)
        c = np.einsum("nji,nj->ni", AV, b_)
        qs = np.maximum(np.einsum("nii->ni", Q).max(axis=1), 1e-300)
        alpha = np.abs(c).max(axis=1) / qs
        alpha = np.where(alpha > 0, alpha, 1.0)
        lam = _nnls(Q / qs[:, None, None], c / (alpha * qs)[:, None], 4 * V.shape[2] + 10)
        uw = np.einsum("nij,nj->ni", V, lam * alpha[:, None])
        u[live] = uw
        if not rays:
            break
        g = np.einsum("nji,nj->ni", A_, np.einsum("nij,nj->ni", A_, uw) - b_)
        g = (g + eps[live, None] * uw) / d  # the gradient in x
        gsize = np.linalg.norm(g, axis=1)
        new = np.zeros((len(live), len(rays), m))
        need = np.zeros((len(live), len(rays)), bool)
        for j, ray in enumerate(rays):
            Rc = ray.R[live]
            # a force f (contact frame) on the ray adds f.h to the objective's slope
            h = np.einsum("nji,nj->ni", Rc, g[:, ray.cols[-3:]])
            if ray.corner is not None:
                gm = np.einsum("nji,nj->ni", Rc, g[:, ray.cols[:3]])
                h += np.cross(gm, ray.corner)
            ht = np.hypot(h[:, 0], h[:, 1])
            need[:, j] = h[:, 2] - ray.mu * ht < -1e-9 * gsize
            k = -ray.mu / np.where(ht > 0, ht, 1.0)
            f = np.stack([h[:, 0] * k, h[:, 1] * k, np.ones(len(live))], 1)
            new[:, j, ray.cols[-3:]] = np.einsum("nij,nj->ni", Rc, f)
            if ray.corner is not None:
                new[:, j, ray.cols[:3]] = np.einsum("nij,nj->ni", Rc, np.cross(ray.corner, f))
        new /= d
        more = need.any(axis=1)
        if not more.any():
            break
        live, V, lam = live[more], V[more], lam[more]
        # keep the generators in use (the others are not needed to reach this solution)
        used = lam > 0
        keep = max(int(used.sum(axis=1).max()), 1)
        order = np.argsort(~used, axis=1, kind="stable")[:, :keep]
        V = (
            np.take_along_axis(V, order[:, None, :], 2)
            * np.take_along_axis(used, order, 1)[:, None]
        )
        add = need[more].any(axis=0)
        V = np.concatenate(
            [V, (new[more][:, add] * need[more][:, add, None]).transpose(0, 2, 1)], 2
        )
    return u


class _Ray(NamedTuple):
    """An exact cone whose rays generate part of u: a point's force (cols its 3 columns,
    corner None) or a sole's corner force (cols the sole's 6, corner its point (3,) in the
    contact frame); R (n, 3, 3) the contact frames, mu."""

    cols: np.ndarray
    R: np.ndarray
    mu: float
    corner: np.ndarray | None


def _rays(blocks, on, R):
    """The :class:`_Ray` of the active contacts ``on`` (R (n, k, 3, 3)), by their columns
    in u."""
    out, o = [], 0
    for c in on:
        bl = blocks[c]
        if bl.kind == "point":
            out.append(_Ray(np.arange(o, o + 3), R[:, c], bl.mu, None))
        elif bl.kind == "surface":
            x0, x1, y0, y1 = bl.sole
            for px, py in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
                out.append(_Ray(np.arange(o, o + 6), R[:, c], bl.mu, np.array([px, py, 0.0])))
        o += SIZES[bl.kind]
    return out


def _ldp(E, h, maxit=None, start=None):
    """min ||t|| s.t. E t >= h per row (E (n, p, r), h (n, p)): t (n, r), feasible (n,) and
    the constraints' multipliers (scaled, n, p). ``start`` (n, p) bool: a first guess of
    the constraints that hold with equality (default: those t = 0 violates).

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
    first = h > 1e-12 if start is None else start & ~zero
    v = _nnls(Q, h, maxit or 4 * p + 10, start=first)
    Ev = np.einsum("npr,np->nr", E, v)
    denom = 1 - np.einsum("np,np->n", h, v)
    rnorm = np.sqrt(np.maximum(np.einsum("nr,nr->n", Ev, Ev) + denom**2, 0))
    feasible = (rnorm > 1e-8) & (denom > 0) & np.isfinite(v).all(axis=1)
    t = Ev / np.where(feasible, denom, 1.0)[:, None] * hs[:, None]
    return t, feasible, v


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
