"""What ``rnea check`` says about a valid robot: its joints (or its tree), base, joint
terms, frames, mass, gravity and warnings, as lines of text."""

from __future__ import annotations

import numpy as np

from ..errors import RneaError, Worded, visible
from ..model import Model


def summary(model: Model) -> list[str]:
    """The lines ``rnea check`` prints for a valid ``model``: its joints, tree, base,
    joint terms, frames, mass, gravity and warnings. A line that names a library argument
    (a load on a frame) is a :class:`rnea.errors.Worded`."""
    kinds = [model.kinds.count(k) for k in ("revolute", "prismatic", "helical")]
    counts = ", ".join(f"{c} {k}" for c, k in zip(kinds, ("revolute", "prismatic", "helical")) if c)
    title = model.name if model.source in (None, model.name) else f"{model.name} ({model.source})"
    lines = [visible(f"{title}: valid, {model.n} joint{'s' if model.n != 1 else ''} ({counts})")]
    # Names as shown: control characters escaped (a name can hold any character).
    joints = [visible(j) for j in model.joint_names]
    links = [visible(name) for name in model.link_names]
    width = max(len(j) for j in joints)
    lwidth = max(len(name) for name in links)
    if model.is_chain:
        for i in range(model.n):
            mass = model.G[i, 3:, 3:].trace() / 3.0
            lines.append(
                f"  {joints[i]:<{width}}  {model.kinds[i]:<9}  "
                f"{links[i]:<{lwidth}}  mass {mass:.6g} kg{_virtual(model, i)}"
            )
    else:
        lines += _outline(model, joints, links)
    if model.expansions:
        shown = ", ".join(
            visible(f"{e.joint} ({e.kind} on {e.link}, {len(e.kernel)} kernel joints)")
            for e in model.expansions[:6]
        )
        more = ", ..." if len(model.expansions) > 6 else ""
        lines.append(
            f"ball, universal and planar joints: {len(model.expansions)} ({shown}{more}), "
            "each its kernel joints above"
        )
    mimics = model.coordinates.mimics
    if mimics:
        names = model.joint_names

        def rule(m):
            offset = f" {'+' if m.offset >= 0 else '-'} {abs(m.offset):g}" if m.offset else ""
            return visible(f"{names[m.joint]} = {m.multiplier:g} {names[m.master]}{offset}")

        shown = ", ".join(rule(m) for m in mimics[:4]) + (", ..." if len(mimics) > 4 else "")
        lines.append(
            f"mimic joints: {len(mimics)} ({shown}); a row holds the "
            f"{len(model.coordinates.names)} independent joints"
        )
    if model.floating:
        lines.append(
            visible(
                f"base: floating, link {model.base_name}, mass "
                f"{np.trace(model.base_G[3:, 3:]) / 3.0:.6g} kg"
            )
        )
    lines += _joint_terms(model)
    if model.frames:
        shown = ", ".join(visible(f.name) for f in model.frames[:6])
        more = ", ..." if len(model.frames) > 6 else ""
        lines.append(
            Worded(
                f"frames: {len(model.frames)} fixed to links ({shown}{more}); a load "
                "(`loads` NAME=FRAME) may act at one",
                ("loads",),
            )
        )
    if model.loops is not None:
        from .loops import loop_lines

        lines += loop_lines(model)
    lines.append(f"total mass: {model.total_mass():.6g} kg")
    if model.description.strip():  # what the robot includes (a hand, a tool), as it says
        lines.append(visible(f"description: {' '.join(model.description.split())}"))
    g = ", ".join(f"{x:g}" for x in model.gravity)
    lines.append(f"gravity: [{g}] m/s^2")
    if model.warnings:
        lines += [
            Worded(f"warning: {visible(w)}", getattr(w, "params", ())) for w in model.warnings
        ]
    else:
        lines.append("warnings: none")
    return lines


def _joint_terms(model) -> list[str]:
    """One line on the joint friction and armature, when there is any: on how many joints,
    and where it came from for a URDF (its <dynamics damping friction>)."""
    counts = {"armature": model.armature, "viscous": model.viscous}
    coulomb = np.asarray(model.coulomb)
    for key in ("coulomb_pos", "coulomb_neg"):
        if getattr(model, key, None) is not None:
            coulomb = np.maximum(coulomb, getattr(model, key))
    counts["Coulomb"] = coulomb
    if getattr(model, "offset", None) is not None:
        counts["offset"] = model.offset
    parts = [
        f"{key} on {int(np.count_nonzero(v))}" for key, v in counts.items() if np.count_nonzero(v)
    ]
    if not parts:
        return []
    line = f"joint friction: {', '.join(parts)} of {model.n} joints"
    if coulomb.any():
        line += f" (Coulomb smoothed as tanh(qd / {float(model.coulomb_velocity.max()):g}))"
    if _is_urdf(model.source):
        line += "; from the URDF's <dynamics damping friction>"
    return [line]


def _is_urdf(source) -> bool:
    """The robot file ``source`` is a URDF, by its root element (robot.urdf, robot.xml or
    a name without suffix alike)."""
    from ..model.builtin import read_text, resolve
    from ..model.files import robot_format

    if not source:
        return False
    try:
        path = resolve(source)
        return robot_format(path, read_text(path, str(source))) == "urdf"
    except RneaError:
        return False


def _outline(model, joints, links) -> list[str]:
    """The tree: each link under its parent, indented, with its joint, kind and mass; the
    link carrying the tip frame {n+1} is marked."""
    rows, stack = [], [(c, 1) for c in reversed([i for i in range(model.n) if model.parent[i] < 0])]
    while stack:
        i, depth = stack.pop()
        rows.append((i, depth))
        stack.extend((c, depth + 1) for c in reversed(model.children[i]))
    heads = [f"{'  ' * d}{links[i]}" for i, d in rows]
    hw = max(len(h) for h in heads)
    jw = max(len(j) for j in joints)
    out = ["  base"]
    for (i, _), head in zip(rows, heads):
        mass = model.G[i, 3:, 3:].trace() / 3.0
        tip = "  (tip {n+1})" if i == model.tip_link else ""
        out.append(
            f"  {head:<{hw}}  joint {joints[i]:<{jw}}  {model.kinds[i]:<9}  mass {mass:.6g} kg"
            f"{tip}{_virtual(model, i)}"
        )
    return out


def _virtual(model, i: int) -> str:
    """ "  (virtual)" for a massless link a ball, universal or planar joint expands into;
    "  (mimic of J)" for a mimic joint (its master, resolved)."""
    virtual = getattr(model, "virtual", None)
    if virtual is not None and virtual[i]:
        return "  (virtual)"
    master = next((m.master for m in model.coordinates.mimics if m.joint == i), None)
    return "" if master is None else f"  (mimic of {visible(model.joint_names[master])})"


__all__ = ["summary"]
