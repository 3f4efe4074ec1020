# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The nodes' parameter tables: documented in the README as declared, values checked."""

import os

from conftest import ROOT
from polode_ros.nodes.settings import check_value, CONTROLLER, markdown_table, PLANT
import pytest


@pytest.mark.parametrize('head, table', [('### plant_sim parameters', PLANT),
                                         ('### controller parameters', CONTROLLER)])
def test_readme_documents_every_parameter_as_declared(head, table):
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as stream:
        text = stream.read()
    assert head + '\n\n' + markdown_table(table) in text


@pytest.mark.parametrize('name, value, reason', [
    ('step_deadline', -1.0, 'below'), ('start_subscribers', 1.5, 'expected'),
    ('command_timeout', float('nan'), 'finite'), ('timing_mode', 'fast', 'one of'),
])
def test_bad_values_are_refused_with_the_reason(name, value, reason):
    p = next(p for p in PLANT + CONTROLLER if p.name == name)
    got = check_value(p, value)
    assert got is not None and reason in got and got.startswith(name)
