"""The YAML emitter of robot descriptions (:func:`to_yaml`): block mappings, matrices in
flow style one row per line, floats in their shortest round-trip form and strings quoted
only where YAML needs it (:func:`quoted`), so that re-reading gives the description exactly.
"""

from __future__ import annotations

import json
import re

from .urdf import FRAMES_NOTE


def _scalar(x) -> str:
    if isinstance(x, bool) or x is None:
        return json.dumps(x)
    if isinstance(x, (int, float)):
        x = float(x)
        if x.is_integer() and abs(x) < 1e15:
            return str(int(x))
        s = repr(x)
        mantissa, e, exp = s.partition("e")
        # YAML 1.1 (PyYAML) reads 1e-05 as a string: it wants a dot and a signed exponent.
        if e:
            if "." not in mantissa:
                mantissa += ".0"
            if exp[0] not in "+-":
                exp = "+" + exp
            s = f"{mantissa}e{exp}"
        return s
    s = str(x)
    import yaml

    if re.fullmatch(r"[A-Za-z_][\w.\-/]*", s, re.ASCII) and yaml.safe_load(s) == s:
        return s
    return quoted(s)


# Characters a YAML double-quoted scalar may hold as they are: printable, and no line break
# (YAML folds a raw NEL, LS or PS into a space) and no BOM.
_YAML_RAW = re.compile(
    "[^\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd\U00010000-\U0010ffff]"
)


def quoted(s: str) -> str:
    """``s`` as a YAML double-quoted scalar that reads back as ``s``, whatever it holds."""

    def escape(m):
        c = ord(m.group())
        return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}" if c < 0x10000 else f"\\U{c:08x}"

    body = s.replace("\\", "\\\\").replace('"', '\\"')
    return '"' + _YAML_RAW.sub(escape, body) + '"'


def comment_text(s: str) -> str:
    """``s`` for a comment line: control characters and line breaks escaped."""
    return _YAML_RAW.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), s)


def _flow(value, indent: int) -> str:
    """A list as YAML flow, a matrix one row per line aligned under the first."""
    if value and isinstance(value[0], list):
        rows = ["[" + ", ".join(_scalar(v) for v in row) + "]" for row in value]
        return "[" + (",\n" + " " * (indent + 1)).join(rows) + "]"
    items = [_scalar(v) for v in value]
    lines, line = [], "["
    for k, item in enumerate(items):
        piece = item + ("]" if k == len(items) - 1 else ",")
        if len(line) > 1 and indent + len(line) + len(piece) > 92:
            lines.append(line.rstrip())
            line = " " * (indent + 1)
        line += piece + " "
    lines.append(line.rstrip())
    return "\n".join(lines)


def _block(d: dict, indent: int, first_prefix: str = "") -> list[str]:
    lines = []
    for i, (key, value) in enumerate(d.items()):
        pad = first_prefix if i == 0 and first_prefix else " " * indent
        head = f"{pad}{key}:"
        if isinstance(value, dict):
            lines.append(head)
            lines.extend(_block(value, indent + 2))
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            lines.append(head)
            for item in value:
                lines.extend(_block(item, indent + 4, " " * (indent + 2) + "- "))
        elif isinstance(value, list):
            lines.append(f"{head} {_flow(value, len(head) + 1)}")
        else:
            lines.append(f"{head} {_scalar(value)}")
    return lines


def to_yaml(d: dict) -> str:
    """The description ``d`` as YAML text, with a header comment on its origin and frames.

    Floats are written in their shortest round-trip form, so re-reading gives ``d`` exactly.
    """
    import textwrap

    src = d.get("source") or {}
    file = comment_text(str(src.get("file", "?")))
    if src.get("format") == "MJCF":
        from .mjcf import FRAMES_NOTE as MJCF_NOTE

        header = [f"Imported from the MJCF {file} by rnea import-mjcf."]
        header.extend(textwrap.wrap(MJCF_NOTE, 88))
        lines = [f"# {h}" for h in header] + _block(d, 0)
        return "\n".join(lines) + "\n"
    header = [f"Imported from the URDF {file} by rnea import-urdf."]
    if src.get("command"):
        header.append(f"Command: {comment_text(str(src['command']))}")
    header.extend(textwrap.wrap(FRAMES_NOTE, 88))
    header.append("Gravity points along the root link's -z, expressed in {0}.")
    lines = [f"# {h}" for h in header] + _block(d, 0)
    return "\n".join(lines) + "\n"
