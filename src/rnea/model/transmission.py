"""Measured efforts that are not joint torques: the per-joint scale from effort to torque.

Many robots log a motor quantity (a current, a motor-side torque) as the joint's "effort".
The robot YAML gives each link's ``transmission``::

    transmission:
      ratio: 100              # reduction: motor turns per joint turn (a sign: turns the other way)
      torque_constant: 0.136  # N m (motor side) per unit of effort, e.g. per A
      rotor_inertia: 1.2e-5   # kg m^2 on the motor side, optional: armature += ratio^2 J

and joint torque = effort * ratio * torque_constant (:func:`effort_scale`); a joint without
one logs its torque as it is (scale 1). A caller's ``override`` replaces it (:func:`effort_scale`'s
``override``; the command line's effort-scale option).
"""

from __future__ import annotations

import difflib
import math

import numpy as np

from ..errors import RneaError
from .model import Model


def joint_index(model: Model | None, key, n: int, where: str) -> int:
    """The 0-based index of joint ``key``: a joint name of ``model`` or a 1-based number
    up to n (``model`` None: numbers only). Raises :class:`RneaError` naming ``where``,
    with the closest name, for any other key."""
    k = str(key).strip()
    if model is not None and k in model.joint_names:
        return model.joint_names.index(k)
    if k.isdigit() and 1 <= int(k) <= n:
        return int(k) - 1
    names = model.joint_names if model is not None else ()
    close = difflib.get_close_matches(k, names, n=1, cutoff=0.5)
    hint = f" (did you mean {close[0]}?)" if close else ""
    known = (
        f"{model.name}'s joints are {', '.join(names)} (or 1..{n})"
        if model is not None
        else f"joints are numbered 1..{n}"
    )
    raise RneaError(f"{where}: unknown joint {k!r}{hint}: {known}")


def _value(x, where: str) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise RneaError(f"{where}: expected a number, got {x!r}") from None
    if not math.isfinite(v) or v == 0.0:
        raise RneaError(f"{where}: a scale must be finite and non-zero, got {x!r}")
    return v


def effort_scale(model: Model | None, override=None, *, n: int | None = None) -> np.ndarray:
    """The factor (n,) that turns each joint's measured effort into its joint torque (N m,
    or N for a prismatic joint): ``tau = effort * scale``.

    By default the robot's: ratio * torque_constant of each link's ``transmission`` (1
    where it has none). ``override`` replaces it: None or "robot" (the robot's), n numbers
    (a sequence or the text "100,13.6,..."), or per joint NAME=VALUE pairs (a mapping, or
    the text "arm_1_joint=13.6,arm_2_joint=-8.7"; a joint is a name or a 1-based number;
    the joints not named keep the robot's scale). ``model`` may be None with ``n`` joints
    (then 1 where nothing is given, and NAME must be a number).

    Args:
        model: The robot, or None (then ``n`` is required).
        override: None or ``"robot"``, n numbers, or NAME=VALUE pairs (see above).
        n: The joint count when ``model`` is None.

    Returns:
        The scale (n,), float64: N m (or N) of joint torque per unit of measured effort.

    Raises:
        RneaError: A wrong count, an unknown joint, or a scale that is zero or not finite.
    """
    try:
        return _effort_scale(model, override, n)
    except RneaError as exc:
        raise exc.naming("effort_scale") from None


def _effort_scale(model: Model | None, override, n: int | None) -> np.ndarray:
    if model is not None:
        n = model.n
        base = np.asarray(model.transmission_ratio * model.torque_constant, dtype=np.float64)
    elif n is None:
        count = None if override is None or isinstance(override, (str, dict)) else len(override)
        if count is None and isinstance(override, str) and "=" not in override:
            count = len([x for x in override.split(",") if x.strip()])
        if count is None:
            raise RneaError("`effort_scale` NAME=VALUE needs a robot for the joint names")
        n = count
        base = np.ones(n)
    else:
        base = np.ones(n)
    where = "`effort_scale`"
    if override is None or (isinstance(override, str) and override.strip() == "robot"):
        return base.copy()
    if isinstance(override, str):
        items = [x.strip() for x in override.split(",") if x.strip()]
        if not items:
            raise RneaError(f"{where}: expected n numbers or NAME=VALUE pairs, got {override!r}")
        pairs = ["=" in x for x in items]
        if any(pairs) and not all(pairs):
            raise RneaError(f"{where} {override!r}: give n numbers or NAME=VALUE pairs, not both")
        override = dict(x.split("=", 1) for x in items) if all(pairs) else items
    out = base.copy()
    if isinstance(override, dict):
        seen = set()
        for key, value in override.items():
            i = joint_index(model, key, n, where)
            if i in seen:
                raise RneaError(f"{where}: joint {key!r} is given twice")
            seen.add(i)
            out[i] = _value(value, f"{where} {key}")
        return out
    values = list(np.ravel(np.asarray(override, dtype=object)))
    if len(values) != n:
        raise RneaError(
            f"{where}: {len(values)} scale(s) for {n} joint(s)"
            + (f" of {model.name}" if model is not None else "")
        )
    return np.array([_value(v, where) for v in values], dtype=np.float64)


def robot_scale(model: Model) -> np.ndarray | None:
    """The robot's own effort scale (n,) when any link has a ``transmission`` whose
    ratio * torque_constant is not 1, else None: the measured columns of a robot with
    transmissions are its efforts, scaled by default."""
    base = effort_scale(model)
    return base if bool(np.any(base != 1.0)) else None


def scale_note(model: Model, scale: np.ndarray) -> str:
    """The line saying which measured columns the robot's transmissions scale."""
    joints = [f"{model.joint_names[i]} x{scale[i]:g}" for i in range(model.n) if scale[i] != 1.0]
    return (
        "the measured efforts are scaled to joint torques by the robot's transmissions "
        f"(ratio * torque_constant): {', '.join(joints)}; `effort_scale` overrides it"
    )


__all__ = ["effort_scale", "joint_index", "robot_scale", "scale_note"]
