# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Errors the user sees: one line naming the file, the key and the reason."""

from polode_ros.errors import ConfigError, ConstraintError, PolodeError


def test_a_config_error_is_one_line_with_file_key_and_reason():
    err = ConfigError('config/x.yaml', 'dampers.u_L.bounds', 'u_min 5 is greater than 1')
    assert str(err) == 'config/x.yaml: dampers.u_L.bounds: u_min 5 is greater than 1'
    assert '\n' not in str(err) and isinstance(err, PolodeError)
    assert (err.source, err.key) == ('config/x.yaml', 'dampers.u_L.bounds')
    assert isinstance(ConstraintError('x'), PolodeError)
