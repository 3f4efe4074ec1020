# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Sphinx configuration of the documentation site (myst-parser pages, numpydoc API).

Built by ``scripts/docs`` (and by ``test/test_docs.py``, warnings as errors).  The pages'
tables of parameters and topics, and the API reference's list of modules, are written at
each build from their one source (:mod:`polode_ros.params.settings`,
``msg_defs/contract.yaml``, the package's folders) into ``_generated/``: none is pasted.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

import generate  # noqa: E402  (docs/generate.py, beside this file)

project = 'polode_ros'
author = 'The polode_ros Authors'
copyright = '2026, The polode_ros Authors'   # noqa: A001  (Sphinx's name)
extensions = ['myst_parser', 'sphinx.ext.autodoc', 'numpydoc']
source_suffix = {'.md': 'markdown', '.rst': 'restructuredtext'}
exclude_patterns = ['_build', '_generated']   # the generated pages are included
myst_heading_anchors = 3
myst_enable_extensions = ['colon_fence']
html_theme = 'alabaster'
html_theme_options = {'description': 'Damping control of polodes: a ROS 2 Jazzy package',
                      'page_width': '1100px', 'sidebar_collapse': True}
html_static_path = []
# numpydoc: the docstrings' sections as written; no member tables of their own
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
autodoc_default_options = {'members': True, 'undoc-members': False, 'show-inheritance': False}
autodoc_member_order = 'bysource'
suppress_warnings = ['myst.header']


def _absolute_values(app, what, name, obj, options, lines):
    """
    Escape the bars of |x| in docstrings: the paper's absolute values, not substitutions.

    The docstrings write a norm or an absolute value as the paper does (|u|, ||x||);
    reStructuredText reads a bar pair as a substitution reference.  Literal text (a block
    after ``::``, an inline literal) and table rows (a line between bars) are left as they
    are.
    """
    block = None                    # the indent of the line that opened a literal block
    for k, line in enumerate(lines):
        row = line.strip()
        indent = len(line) - len(line.lstrip())
        if block is not None and (not row or indent > block):
            continue
        block = indent if row.endswith('::') else None
        if '|' in row and not row.startswith('+') and not (row[:1] == row[-1:] == '|'):
            parts = line.split('``')
            lines[k] = '``'.join(p if i % 2 else p.replace('|', '\\|')
                                 for i, p in enumerate(parts))


def setup(app):
    """Write the generated pages before Sphinx reads the sources; the docstrings' bars."""
    app.connect('builder-inited', lambda _app: generate.write_all())
    app.connect('autodoc-process-docstring', _absolute_values)
