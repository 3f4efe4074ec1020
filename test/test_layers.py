# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The package's import structure: layers, no circles, no private names across modules."""

import ast
import os

from conftest import ROOT

PACKAGE = os.path.join(ROOT, 'polode_ros')
# what each layer may import from the package (beside itself and the shared leaves)
LEAVES = {'polode_ros', 'polode_ros.errors', 'polode_ros.yaml_loader'}
ALLOWED = {
    'mechanics': set(),
    'models': {'mechanics'},
    'simulation': {'mechanics', 'models'},
    'inputs': set(),
    'control': {'mechanics', 'models'},
    'estimation': {'mechanics', 'models', 'simulation'},
    # the kernels' cache, filled from every layer that compiles (the nodes load it)
    'precompile': {'mechanics', 'models', 'simulation', 'control', 'estimation'},
    # the nodes' parameters as data: the tables, their checks, the docs' tables
    'params': {'mechanics', 'models', 'control'},
    # each node's loop as a pure class (what the node does between its topics)
    'loops': {'mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation'},
    'nodes': {'mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation',
              'precompile', 'loops', 'params'},
    'studies': {'mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation'},
    'ros_tools': {'mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation',
                  'nodes', 'studies', 'params'},
    'bench': {'mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation', 'nodes',
              'studies', 'ros_tools', 'params'},
    'study': {'studies'},
}
NO_ROS = ('mechanics', 'models', 'simulation', 'control', 'inputs', 'estimation', 'precompile',
          'studies', 'loops', 'params')


def _modules():
    for folder, _, files in os.walk(PACKAGE):
        for name in files:
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, '.')
                yield rel.removesuffix('.__init__'), path


def _imports(path):
    """Yield (module imported, names imported from it) for every import in ``path``."""
    with open(path, encoding='utf-8') as stream:
        tree = ast.parse(stream.read())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module, tuple(a.name for a in node.names)


def _layer(module):
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else None


def _graph():
    mods = dict(_modules())
    graph = {}
    for mod, path in mods.items():
        deps = set()
        for target, names in _imports(path):
            if not target.startswith('polode_ros'):
                continue
            deps.add(target)
            for n in names:             # "from polode_ros.x import y" may import module y
                if f'{target}.{n}' in mods:
                    deps.add(f'{target}.{n}')
        graph[mod] = deps & set(mods)
    return mods, graph


def test_each_layer_imports_only_the_layers_below_it():
    mods, graph = _graph()
    wrong = []
    for mod, deps in graph.items():
        layer = _layer(mod)
        if layer is None:
            continue
        for dep in deps:
            other = _layer(dep)
            if dep in LEAVES or other == layer:
                continue
            if other not in ALLOWED.get(layer, set()):
                wrong.append(f'{mod} imports {dep}')
    assert not wrong, wrong


def test_every_module_is_in_a_known_layer():
    mods, _ = _graph()
    unknown = sorted(m for m in mods if m not in LEAVES and _layer(m) not in ALLOWED)
    assert not unknown, unknown


def test_no_import_circles():
    _, graph = _graph()
    state, circles = {}, []

    def visit(mod, stack):
        state[mod] = 'open'
        for dep in sorted(graph[mod]):
            if dep == mod or dep.startswith(mod + '.'):
                continue
            if state.get(dep) == 'open':
                circles.append(stack[stack.index(dep):] + [dep])
            elif dep not in state:
                visit(dep, stack + [dep])
        state[mod] = 'done'

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [mod])
    # a package __init__ is imported by its modules' loading anyway: not a circle
    circles = [c for c in circles if not any(c[0].startswith(m + '.') for m in c[1:])]
    assert not circles, circles


def test_no_private_name_is_imported_from_another_module():
    mods, _ = _graph()
    found = []
    for mod, path in mods.items():
        for target, names in _imports(path):
            for n in names:
                if n.startswith('_') and not n.startswith('__') and target != mod:
                    found.append(f'{mod}: from {target} import {n}')
            if any(part.startswith('_') and not part.startswith('__')
                   for part in target.split('.')):
                found.append(f'{mod}: import {target}')
    assert not found, found


def test_library_code_imports_no_ros():
    mods, _ = _graph()
    ros = ('rclpy', 'std_msgs', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
           'rosgraph_msgs', 'std_srvs', 'lifecycle_msgs')
    found = [f'{mod} imports {target}' for mod, path in mods.items()
             if _layer(mod) in NO_ROS for target, _ in _imports(path)
             if target.split('.')[0] in ros]
    assert not found, found
