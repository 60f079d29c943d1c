"""Loading robots: from a YAML or URDF file, or by the name of a built-in robot.

Built-in robots are the YAML files in ``robots/`` beside this module, as package data.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import RobotError
from .files import read_text, robot_format
from .model import Model, parse_yaml


def _robots_dir() -> Path:
    return Path(__file__).resolve().parent / "robots"


def builtin_names() -> list[str]:
    """Names of the built-in robots.

    Returns:
        The names ``load_robot`` takes, sorted (``"ur5"``, ``"panda"``, ...).
    """
    return sorted(p.stem for p in _robots_dir().glob("*.yaml"))


def closest(name: str, names) -> str | None:
    """The one of ``names`` that ``name`` probably meant (case aside, a letter or two off),
    or None."""
    import difflib

    names = list(names)
    by_lower = {n.lower(): n for n in names}
    if name.lower() in by_lower:
        return by_lower[name.lower()]
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=1, cutoff=0.6)
    return by_lower[close[0]] if close else None


def builtin_path(name: str) -> Path:
    path = _robots_dir() / f"{name}.yaml"
    # Listed, not probed: on a file system that ignores case, 'UR5' would open ur5.yaml.
    if name not in builtin_names() or not path.is_file():
        guess = closest(name, builtin_names())
        hint = f"did you mean '{guess}'? " if guess else ""
        raise RobotError(
            f"unknown robot '{name}': not a file and not a built-in robot "
            f"({hint}built-in: {', '.join(builtin_names())})"
        )
    return path


def _looks_like_path(spec: str) -> bool:
    return (
        os.sep in spec
        or "/" in spec
        or spec.lower().endswith((".yaml", ".yml", ".urdf", ".xml"))
        or os.path.exists(spec)
    )


def resolve(spec) -> Path:
    """The file behind ``spec``: a path, or the YAML of the built-in robot of that name."""
    spec = str(spec)
    if _looks_like_path(spec):
        return Path(spec)
    return builtin_path(spec)


def load_robot(
    spec, *, tip: str | None = None, lock=False, base: str | None = None, floating: bool = False
) -> Model:
    """A :class:`Model` from a YAML or URDF path or a built-in robot's name (e.g. ``"ur5"``).

    ``tip``, ``lock``, ``base`` and ``floating`` choose what a URDF becomes (see
    :func:`rnea.model.urdf.import_urdf`); they are an error for a YAML robot, which has
    made those choices already.

    Args:
        spec: A path (YAML robot description, URDF or MJCF, known by its root element) or
            the name of a built-in robot (:func:`builtin_names`).
        tip: URDF only: the link the end-effector frame {n+1} is fixed to (default: the
            whole tree's last link).
        lock: URDF only: joint names held at 0, or True for every joint off the chain
            base -> tip.
        base: URDF only: the link that becomes the base {0}.
        floating: URDF only: make the root link a free (floating) base.

    Returns:
        The validated, immutable robot model.

    Raises:
        RobotError: The file cannot be read or is not a valid robot, or a URDF option is
            given for a YAML robot.
    """
    path = resolve(spec)
    source = str(spec)
    text = read_text(path, source)
    kind = robot_format(path, text)  # by the root element, whatever the file's name
    if kind == "urdf":
        from .urdf import model_from_urdf_text

        return model_from_urdf_text(text, source, **urdf_options(tip, lock, base, floating))
    check_no_urdf_options(source, tip, lock, base, floating)
    if kind == "mjcf":
        from .mjcf import model_from_mjcf

        return model_from_mjcf(path, source)
    return parse_yaml(text, source)


def urdf_options(tip=None, lock=False, base=None, floating=False) -> dict:
    """The keyword arguments of :func:`rnea.model.urdf.import_urdf` that were given."""
    out = {"floating": True} if floating else {}
    if tip is not None:
        out["tip"] = tip
    if lock:
        out["lock"] = lock if lock is True or isinstance(lock, str) else tuple(lock)
    if base is not None:
        out["base"] = base
    return out


def check_no_urdf_options(source, tip=None, lock=False, base=None, floating=False):
    given = [
        flag
        for flag, v in (
            ("`tip`", tip),
            ("`lock`", lock),
            ("`base`", base),
            ("`floating`", floating),
        )
        if v not in (None, False, (), [])
    ]
    if given:
        raise RobotError(
            f"{', '.join(given)} only appl{'ies' if len(given) == 1 else 'y'} "
            "to a URDF robot (this robot's description fixes its tree and tip "
            "already)",
            source,
            params=tuple(g.strip("`") for g in given),
        )


__all__ = [
    "builtin_names",
    "builtin_path",
    "check_no_urdf_options",
    "closest",
    "load_robot",
    "read_text",
    "resolve",
    "urdf_options",
]
