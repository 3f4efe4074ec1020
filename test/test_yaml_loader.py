# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""YAML read as ROS's parameter parser reads it: 1e8 is a number."""

from polode_ros import yaml_loader
import yaml


def test_exponent_numbers_are_floats_where_plain_pyyaml_reads_strings():
    text = 'a: 1e8\nb: 1.0e-3\nc: -2E+2\nd: 12\ne: "1e8"\nf: .5\n'
    assert yaml.safe_load(text)['a'] == '1e8'                   # YAML 1.1
    got = yaml_loader.load(text)
    assert got == {'a': 1e8, 'b': 1e-3, 'c': -200.0, 'd': 12, 'e': '1e8', 'f': 0.5}
    assert isinstance(got['d'], int)
