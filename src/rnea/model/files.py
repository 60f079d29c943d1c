"""Bounded reading of robot files (YAML or URDF): the text of a file, at most
:data:`rnea.model.model.MAX_ROBOT_BYTES` of it, with read errors as one-line
:class:`RobotError`.
"""

from __future__ import annotations

from ..errors import RobotError
from .model import MAX_ROBOT_BYTES


def read_text(path, source: str, what: str = "robot") -> str:
    """The UTF-8 text of a robot (or URDF) file, read errors as one-line RobotError."""
    try:
        with open(path, "rb") as f:
            # One byte over the limit is enough to refuse, without reading a huge file.
            data = f.read(MAX_ROBOT_BYTES + 1)
        if len(data) > MAX_ROBOT_BYTES:
            raise RobotError(f"the {what} file is larger than {MAX_ROBOT_BYTES // 2**20} MiB",
                             source)
        # Universal newlines, as Path.read_text gives.
        return data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    except FileNotFoundError:
        raise RobotError("no such file", source) from None
    except IsADirectoryError:
        raise RobotError(f"is a directory, expected a {what} file", source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read: {getattr(exc, 'strerror', None) or exc}", source) from None
