"""Edits of a :class:`Model` (immutable: each returns a new one): another gravity
(:func:`with_gravity`; :func:`parse_gravity` reads ``X,Y,Z``) and a point mass carried by the
tip link (:func:`with_payload`; :func:`parse_payload` reads ``MASS[:X,Y,Z]``). Errors name the
edit (```gravity```, ```payload```) among their ``params``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import RneaError
from . import lie
from .model import Model


def with_gravity(model: Model, gravity) -> Model:
    """``model`` with another gravity (the base acceleration is then (0, -gravity)).

    Args:
        model: The robot.
        gravity: The gravity vector (3,), m/s^2, in {0}.

    Returns:
        A new model; ``model`` is unchanged."""
    g = np.asarray(gravity, dtype=np.float64)
    if g.shape != (3,) or not np.isfinite(g).all():
        raise RneaError(
            f"`gravity`: expected 3 finite numbers X,Y,Z (m/s^2), got "
            f"{np.asarray(gravity).tolist()}",
            params=("gravity",),
        )
    return dataclasses.replace(model, gravity=g)


def with_payload(model: Model, mass: float, point=(0.0, 0.0, 0.0)) -> Model:
    """``model`` whose tip link (the one {n+1} is fixed to) also carries a point mass.

    The point mass's spatial inertia, diag(0, 0, 0, m, m, m) in a frame {p} at the point,
    is expressed in the tip link's frame {t} as Ad_{T_pt}^T G_p Ad_{T_pt} (T_pt the pose of
    {t} in {p}) and added to G_t, which is then a general symmetric 6x6 matrix ({t} stays
    where it was, no longer at the combined centre of mass). The frames, the tip and the
    name stay; the description says what was added.

    Args:
        model: The robot.
        mass: The payload's mass, kg, finite and >= 0.
        point: Where it sits (3,), m, in the end-effector frame {n+1}.

    Returns:
        A new model; ``model`` is unchanged.

    Raises:
        RneaError: The mass or the point is not finite (or the mass is negative).
    """
    m = float(mass)
    p = np.asarray(point, dtype=np.float64)
    if not (np.isfinite(m) and m >= 0):
        raise RneaError(
            f"`payload`: the mass must be finite and >= 0 kg, got {mass!r}", params=("payload",)
        )
    if p.shape != (3,) or not np.isfinite(p).all():
        raise RneaError(
            f"`payload`: expected the point as 3 finite numbers x,y,z (m), got "
            f"{np.asarray(point).tolist()}",
            params=("payload",),
        )
    if model.n == 0:
        raise RneaError("`payload`: the robot has no links to carry it", params=("payload",))
    T_p_np1 = np.eye(4)
    T_p_np1[:3, 3] = -p  # {n+1} seen from {p}: {p} is {n+1} moved by p
    T_pt = T_p_np1 @ model.T_tip_n
    Ad = lie.adjoint(T_pt)
    Gp = np.diag([0.0, 0.0, 0.0, m, m, m])
    G = np.array(model.G)
    t = model.tip_link
    G[t] = G[t] + Ad.T @ Gp @ Ad
    G[t] = 0.5 * (G[t] + G[t].T)  # exactly symmetric
    what = f"payload {m:g} kg at {p.tolist()} in {{n+1}}"
    description = f"{model.description}; {what}" if model.description else what
    return dataclasses.replace(model, G=G, description=description)


def parse_gravity(text: str) -> np.ndarray:
    """'0,0,-9.81' -> array([0, 0, -9.81])."""
    parts = [s.strip() for s in str(text).split(",")]
    try:
        g = np.array([float(s) for s in parts])
    except ValueError:
        g = None
    if g is None or g.shape != (3,) or not np.isfinite(g).all():
        raise RneaError(
            f"`gravity`: expected X,Y,Z (3 finite numbers, m/s^2), got '{text}'",
            params=("gravity",),
        )
    return g


def parse_payload(text: str) -> tuple[float, np.ndarray]:
    """'3' -> (3.0, origin); '3:0,0,0.1' -> (3.0, array([0, 0, 0.1]))."""
    mass, sep, point = str(text).partition(":")
    try:
        m = float(mass)
        p = np.array([float(s) for s in point.split(",")]) if sep else np.zeros(3)
    except ValueError:
        m, p = None, None
    if (
        m is None
        or p is None
        or p.shape != (3,)
        or not np.isfinite(p).all()
        or not np.isfinite(m)
        or m < 0
    ):
        raise RneaError(
            f"`payload`: expected MASS or MASS:X,Y,Z (kg >= 0; m, in {{n+1}}), got '{text}'",
            params=("payload",),
        )
    return m, p


__all__ = ["parse_gravity", "parse_payload", "with_gravity", "with_payload"]
