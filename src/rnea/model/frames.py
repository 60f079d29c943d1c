"""Named frames fixed to the links of a :class:`rnea.Model` (``Model.frames``).

A frame is a pose that moves rigidly with one link: a URDF link merged into its parent by a
fixed (or locked) joint, a foot sole, a tool flange. It has no inertia of its own (that is
merged into the link's). Each is a :class:`Frame` (name, parent, M):

* ``parent``: the 0-based index of the link it is fixed to, or -1 for the base ({0} of a
  fixed base, {b} of a floating one);
* ``M`` (4, 4): the frame's pose in its parent's frame {parent} (the link's {i}, at its
  centre of mass; {0} or {b} for the base), constant.

So the frame's pose in {0} is T_{0,parent}(q) M. In the YAML description they are the
top-level ``frames`` list, each ``{name, parent, M}`` with ``parent`` a link's name or
``base``. Names are distinct, and distinct from the links' and the base's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import RobotError

#: Keys of one entry of the top-level ``frames`` list.
FRAME_KEYS = ("name", "parent", "M")


class Frame(NamedTuple):
    """A named frame fixed to a link: ``parent`` the link's 0-based index (-1 the base),
    ``M`` (4, 4, read-only) its pose in the parent's frame."""

    name: str
    parent: int
    M: np.ndarray


def checked_frames(frames, n: int, link_names, base_name: str, source) -> tuple:
    """``frames`` (Frame or (name, parent, M) items) as a tuple of :class:`Frame`, each M
    a read-only float array; bad parents, poses or names are one-line errors."""
    from .model import check_se3

    out, seen = [], set(link_names) | {base_name, "base"}
    for k, item in enumerate(frames or ()):
        name, parent, M = item
        where = f"frames[{k}]"
        name = str(name)
        if name in seen:
            what = "a link's or the base's" if name not in {f.name for f in out} else "another"
            raise RobotError(f"frame name '{name}' is already {what} name", source, where)
        seen.add(name)
        if isinstance(parent, bool) or int(parent) != parent or not -1 <= parent < n:
            raise RobotError(f"parent must be a link index -1..{n - 1}, got {parent!r}",
                             source, where)
        M = np.array(M, dtype=np.float64)
        if M.shape != (4, 4) or not np.isfinite(M).all():
            raise RobotError("M must be a finite 4x4 pose", source, f"{where}.M")
        check_se3(M, source, f"{where}.M")
        M.setflags(write=False)
        out.append(Frame(name, int(parent), M))
    return tuple(out)


def parse_frames(raw, names, base_name: str, num, source) -> tuple:
    """The YAML ``frames`` list as (name, parent index, M) triples (checked further by
    :func:`checked_frames`)."""
    from .model import _check_keys, _name

    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise RobotError("expected a list of {name, parent, M}", source, "frames")
    index = {name: i for i, name in enumerate(names)}
    out = []
    for k, entry in enumerate(raw):
        where = f"frames[{k}]"
        if not isinstance(entry, dict) or "name" not in entry or "M" not in entry:
            raise RobotError("expected a mapping with name, parent and M", source, where)
        _check_keys(entry, FRAME_KEYS, where, source)
        parent = _name(entry.get("parent", "base"), source, f"{where}.parent")
        if parent in ("base", base_name):
            p = -1
        elif parent in index:
            p = index[parent]
        else:
            raise RobotError(f"unknown parent link '{parent}'", source, f"{where}.parent")
        out.append((_name(entry["name"], source, f"{where}.name"), p,
                    num.array(entry["M"], (4, 4), f"{where}.M")))
    return tuple(out)


def frames_to_yaml(model) -> list:
    """``model.frames`` as the YAML's ``frames`` list."""
    return [{"name": f.name,
             "parent": "base" if f.parent < 0 else model.link_names[f.parent],
             "M": f.M.tolist()} for f in model.frames]


def find_frame(model, name: str) -> Frame | None:
    """The frame of ``model`` called ``name``, or None."""
    return next((f for f in model.frames if f.name == name), None)


__all__ = ["FRAME_KEYS", "Frame", "checked_frames", "find_frame", "frames_to_yaml",
           "parse_frames"]
