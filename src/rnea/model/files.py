"""Bounded reading of robot files (YAML or URDF): the text of a file, at most
:data:`rnea.model.files.MAX_ROBOT_BYTES` of it, with read errors as one-line
:class:`RobotError`.
"""

from __future__ import annotations

import os
import stat

from ..errors import RobotError

#: Largest robot file (YAML, URDF or MJCF), bytes.
MAX_ROBOT_BYTES = 64 * 2**20

#: The text of each pipe read (a robot given as ``<(...)``), by (device, inode): a pipe
#: can be read once, and the command may load the robot twice (to check it, then for its
#: workers).
_pipes: dict = {}


def _pipe(path):
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino) if stat.S_ISFIFO(st.st_mode) else None


def xml_root(text: str) -> str | None:
    """The name of the root element of an XML text (``"robot"`` for a URDF, ``"mujoco"``
    for an MJCF), or None when the text does not start as XML does. A byte-order mark,
    whitespace, the XML declaration, processing instructions, comments (of any length)
    and a doctype before it are skipped, in one pass."""
    i, n = 0, len(text)
    if text.startswith("\ufeff"):
        i = 1
    while True:
        while i < n and text[i] in " \t\r\n":
            i += 1
        for opener, closer in (
            ("<?", "?>"),
            ("<!--", "-->"),
            ("<!DOCTYPE", ">"),
            ("<!doctype", ">"),
        ):
            if text.startswith(opener, i):
                end = text.find(closer, i + len(opener))
                if end < 0:
                    return None
                i = end + len(closer)
                break
        else:
            break
    if not text.startswith("<", i):
        return None
    j = i + 1
    while j < n and text[j] not in " \t\r\n/>":
        j += 1
    return text[i + 1 : j] or None


def robot_format(path, text: str) -> str:
    """What a robot file is, "urdf", "mjcf" or "yaml": by the root element of its text
    (<robot>, <mujoco>) whatever its name (a URDF saved as robot.xml or with no suffix),
    else a ``.urdf`` file is a URDF (its own parser says what is wrong) and the rest YAML."""
    root = xml_root(text)
    if root == "robot" or (root is None and str(path).lower().endswith(".urdf")):
        return "urdf"
    return "mjcf" if root == "mujoco" else "yaml"


def read_text(path, source: str, what: str = "robot") -> str:
    """The UTF-8 text of a robot (or URDF) file, read errors as one-line RobotError; a
    pipe's text is read once (the same text again after)."""
    pipe = _pipe(path)
    if pipe is not None and pipe in _pipes:
        return _pipes[pipe]
    text = _read_text(path, source, what)
    if pipe is not None:
        _pipes[pipe] = text
    return text


def _read_text(path, source: str, what: str) -> str:
    try:
        with open(path, "rb") as f:
            # One byte over the limit is enough to refuse, without reading a huge file.
            data = f.read(MAX_ROBOT_BYTES + 1)
        if len(data) > MAX_ROBOT_BYTES:
            raise RobotError(
                f"the {what} file is larger than {MAX_ROBOT_BYTES // 2**20} MiB", source
            )
        # Universal newlines, as Path.read_text gives.
        return data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    except FileNotFoundError:
        raise RobotError("no such file", source) from None
    except IsADirectoryError:
        raise RobotError(f"is a directory, expected a {what} file", source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read: {getattr(exc, 'strerror', None) or exc}", source) from None
