# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
YAML loading with the number syntax engineers write (``1e8``, ``1.0e-3``).

PyYAML follows YAML 1.1, which reads ``1e8`` as a string; ROS's own parameter-file parser
(rcl_yaml_param_parser) reads it as a double.  This loader resolves such scalars as floats, so
config files mean the same to the library and to ``--params-file``.
"""

import re

import yaml


class Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e8``-style scalars as floats."""


Loader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                    |\.[0-9_]+(?:[eE][-+][0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
    list('-+0123456789.'))


def load(stream):
    """Parse one YAML document from a string or stream (safe: plain data only)."""
    return yaml.load(stream, Loader=Loader)
