"""The model layer: robot descriptions and what they become.

model        the :class:`Model` (rigid bodies, screw axes, joint terms) from a YAML
             description (:func:`parse_yaml`, :func:`from_dict`); lie: SE(3) helpers;
             expressions: parameter expressions in descriptions
urdf         URDF import (a chain of a URDF as a description); yaml_writer: descriptions
             written back as YAML
files        bounded reading of robot files; builtin: robots by built-in name or path
"""

from .builtin import builtin_names, builtin_path, load_robot, resolve
from .model import Model, from_dict, parse_yaml

__all__ = [
    "Model",
    "builtin_names",
    "builtin_path",
    "from_dict",
    "load_robot",
    "parse_yaml",
    "resolve",
]
