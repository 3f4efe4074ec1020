# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The documentation's generated parts, each from its one source, into ``docs/_generated/``.

- ``params_<node>.md``: each node's parameter table (:func:`polode_ros.params.settings.
  markdown_table` of its table of :class:`~polode_ros.params.settings.Param`);
- ``topics.md``: the wire contract's topics and their layouts
  (:func:`polode_ros.nodes.contract.markdown_topics`);
- ``api.md``: the API reference, one section a module of the package, from its docstrings.

Run by ``conf.py`` at each build; ``python docs/generate.py`` writes them alone.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(HERE, '_generated')
# the API reference's chapters: the package's folders from the bottom layer up
LAYERS = (('mechanics', 'The engine'), ('models', 'Models in code'),
          ('simulation', 'Simulation'), ('control', 'Controllers'),
          ('estimation', 'Estimation'), ('inputs', 'Input rules'),
          ('params', 'Parameters as data'),
          ('precompile', "The kernels' cache"), ('loops', "The nodes' loops"),
          ('nodes', 'ROS 2 nodes'),
          ('studies', 'Studies'), ('ros_tools', 'ROS tooling'), ('bench', 'Benchmarks'))


def modules(layer):
    """Return the dotted names of a layer's modules; a layer that is one module, itself."""
    pkg = os.path.join(ROOT, 'polode_ros')
    if os.path.isfile(os.path.join(pkg, layer + '.py')):
        return [f'polode_ros.{layer}']
    found = []
    for folder, dirs, files in os.walk(os.path.join(pkg, layer)):
        dirs[:] = sorted(d for d in dirs if d != '__pycache__')
        for name in sorted(files):
            if name.endswith('.py') and name != '__init__.py':
                rel = os.path.relpath(os.path.join(folder, name[:-3]), ROOT)
                found.append(rel.replace(os.sep, '.'))
    return found


def api_page():
    """Return the API reference page: an automodule a module, by layer."""
    lines = ['# API reference', '',
             'Every module of the package, from its docstrings (numpydoc), by layer from the '
             'bottom up: a layer imports only layers listed before it '
             '(`test/test_layers.py`).', '']
    for layer, title in LAYERS:
        lines += [f'## {title} (`polode_ros.{layer}`)', '']
        for mod in modules(layer):
            lines += [f'### `{mod}`', '', '```{eval-rst}', f'.. automodule:: {mod}', '```',
                      '']
    return '\n'.join(lines)


def write_all(out=OUT):
    """Write every generated page into ``out``; return their paths."""
    sys.path.insert(0, ROOT)
    from polode_ros.nodes.contract import markdown_topics
    from polode_ros.params.settings import CONTROLLER, DRIVER, ESTIMATOR, markdown_table, PLANT
    os.makedirs(out, exist_ok=True)
    pages = {'topics.md': markdown_topics(), 'api.md': api_page()}
    for node, table in (('plant_sim', PLANT), ('controller', CONTROLLER),
                        ('mr_damper_driver', DRIVER), ('state_estimator', ESTIMATOR)):
        pages[f'params_{node}.md'] = markdown_table(table)
    paths = []
    for name, text in pages.items():
        path = os.path.join(out, name)
        old = open(path, encoding='utf-8').read() if os.path.exists(path) else None
        if old != text:                 # unchanged files keep their time: no rebuild
            with open(path, 'w', encoding='utf-8') as stream:
                stream.write(text)
        paths.append(path)
    return paths


if __name__ == '__main__':
    for p in write_all():
        print(p)
