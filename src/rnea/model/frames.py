"""Named frames fixed to the links of a :class:`rnea.Model` (``Model.frames``).

A frame is a pose that moves rigidly with one link: a URDF link merged into its parent by a
fixed (or locked) joint, a foot sole, a tool flange. It has no inertia of its own (that is
merged into the link's). Each is a :class:`Frame` (name, parent, M):

* ``parent``: the 0-based index of the link it is fixed to, or -1 for the base ({0} of a
  fixed base, {b} of a floating one);
* ``M`` (4, 4): the frame's pose in its parent's frame {parent} (the link's {i}, at its
  centre of mass; {0} or {b} for the base), constant.

So the frame's pose in {0} is T_{0,parent}(q) M. In the YAML description they are the
top-level ``frames`` list, each ``{name, parent, M}`` with ``parent`` a link's name,
``base``, or an earlier frame's name (the frame is then fixed to that frame's link, M in
that frame); ``link`` is the same key under another name (one of the two). Names are
distinct, and distinct from the links' and the base's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Keys of one entry of the top-level ``frames`` list.
FRAME_KEYS = ("name", "parent", "link", "M")


class Frame(NamedTuple):
    """A named frame fixed to a link: ``parent`` the link's 0-based index (-1 the base),
    ``M`` (4, 4, read-only) its pose in the parent's frame."""

    name: str
    parent: int
    M: np.ndarray


def frames_to_yaml(model) -> list:
    """``model.frames`` as the YAML's ``frames`` list."""
    return [
        {
            "name": f.name,
            "parent": "base" if f.parent < 0 else model.link_names[f.parent],
            "M": f.M.tolist(),
        }
        for f in model.frames
    ]


def find_frame(model, name: str) -> Frame | None:
    """The frame of ``model`` called ``name``, or None."""
    return next((f for f in model.frames if f.name == name), None)


__all__ = ["FRAME_KEYS", "Frame", "find_frame", "frames_to_yaml"]
