# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The documentation: the site builds with warnings as errors, and every code block holds.

Each fenced block of the README and of ``docs/*.md`` is checked by its kind: ``bash``
blocks command by command against what they name (a script, a module's command line and
each option it is given, a node and its parameters file or parameters, a topic of the
contract, a parameter of a node; the study commands that take seconds run as written),
``yaml`` blocks parse, ``text`` blocks are text.  A
command whose program this test does not know fails it, so a new kind of command in the
docs comes with its check.
"""

import functools
import glob
import os
import re
import shlex
import subprocess
import sys

from conftest import executables, ROOT
from polode_ros.nodes import contract
from polode_ros.params.settings import check_value, NODES, read_params_file
import pytest
import yaml

PAGES = ['README.md'] + sorted(os.path.relpath(p, ROOT)
                               for p in glob.glob(os.path.join(ROOT, 'docs', '*.md')))
# programs of a user's set-up that the docs show and this test leaves to the user's machine
# (a workspace, a clone, rosdep): each is a standard tool with no package-specific argument
SET_UP = {'colcon', 'source', 'git', 'mkdir', 'cd', 'rosdep', 'pip', 'uv', 'export', 'dask',
          'for', 'done'}
# the options of ros2 topic and ros2 bag that take a value (not a topic)
VALUED = {'--qos-reliability', '--qos-durability', '--qos-depth', '--qos-profile', '-o',
          '--output', '-s', '--storage', '--qos-history', '-r', '--rate'}
EXECUTABLES = executables()         # console script -> 'module:function' (setup.py)


def blocks(page):
    """Yield (info, first line number, text) of every fenced block of ``page``."""
    with open(os.path.join(ROOT, page), encoding='utf-8') as stream:
        lines = stream.read().split('\n')
    k = 0
    while k < len(lines):
        m = re.match(r'^```(\S*)', lines[k])
        if m:
            end = next(j for j in range(k + 1, len(lines)) if lines[j].startswith('```'))
            yield m.group(1), k + 1, '\n'.join(lines[k + 1:end])
            k = end
        k += 1


def commands(text):
    """Return a bash block's commands as argument lists (continuations joined, no comments)."""
    out = []
    for line in text.replace('\\\n', ' ').split('\n'):
        words = shlex.split(line, comments=True)
        cmd = []
        for w in words + ['&&']:
            if w in ('&&', ';', '||'):
                if cmd:
                    out.append(cmd)
                cmd = []
            else:
                cmd.append(w)
    return out


@functools.lru_cache(maxsize=None)
def help_text(module, sub=None):
    """Return ``python -m module [sub] --help``'s output; fail where it does not answer."""
    args = [sys.executable, '-m', module] + ([sub] if sub else []) + ['--help']
    res = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, OPENBLAS_NUM_THREADS='1'))
    assert res.returncode == 0, f'{" ".join(args[1:])}: {res.stderr[-400:]}'
    return res.stdout


def _options(words):
    """Return the long options a usage line gives (``[--out DIR]`` gives ``--out``)."""
    return [re.sub(r'[^\w-].*$', '', w.lstrip('[')) for w in words
            if w.lstrip('[').startswith('--')]


# the study commands that take seconds: the docs' lines run as written (their optional
# [...] parts left out), in a folder of their own
RUN = {'analyze', 'stability', 'road', 'weighting', 'elements'}


def _required(words):
    """Return a usage line's words without its optional ``[...]`` groups."""
    out, depth = [], 0
    for w in words:
        depth += w.count('[') if w.startswith('[') else 0
        if not depth:
            out.append(w)
        depth -= w.count(']') if depth and w.endswith(']') else 0
    return out


def check_python(words, cwd=None):
    """``python -m MODULE [SUB] ...``: the module answers --help and knows every option."""
    module = words[words.index('-m') + 1]
    rest = words[words.index('-m') + 2:]
    sub = rest[0] if module == 'polode_ros.study' and rest and rest[0][0].isalpha() else None
    text = help_text(module, sub)
    for opt in _options(rest):
        assert opt in text, f'{module} {sub or ""}: no option {opt}'
    if sub in RUN and cwd is not None:
        args = [sys.executable, '-m', module, *_required(rest)]
        res = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300,
                             env=dict(os.environ, OPENBLAS_NUM_THREADS='1'))
        assert res.returncode == 0, f'{" ".join(args[1:])}: {res.stderr[-600:]}'
        assert res.stdout.strip() or os.listdir(cwd), f'{" ".join(args[1:])}: no output'


def _param(node, name, value=None):
    table = {p.name: p for p in NODES[node]}
    assert name in table, f'{node} has no parameter {name}'
    if value is not None:
        reason = check_value(table[name], yaml.safe_load(value))
        assert reason is None, reason


def check_ros2(words):
    """``ros2 run|topic|param|bag ...``: what it names is the package's."""
    verb = words[1]
    topics = {t['name'] for t in contract.load_contract()['topics'].values()}
    if verb == 'run':
        assert words[2] == 'polode_ros' and words[3] in EXECUTABLES, words
        node = words[3]
        if '--ros-args' not in words:
            return
        args = words[words.index('--ros-args') + 1:]
        for k, w in enumerate(args):
            if w == '--params-file':
                path = os.path.join(ROOT, args[k + 1])
                assert os.path.isfile(path), path
                read_params_file(path, node)
            elif w == '-p':
                name, value = args[k + 1].split(':=', 1)
                _param(node, name, value)
    elif verb in ('topic', 'bag'):
        rest = words[3:]
        for k, w in enumerate(rest):
            if w.startswith('-') or (k and rest[k - 1] in VALUED):
                continue
            assert w.lstrip('/') in topics | {'diagnostics', 'clock'}, w
    elif verb == 'param' and len(words) > 4:
        node = words[3].rsplit('/', 1)[-1]
        _param(node, words[4], words[5] if words[2] == 'set' else None)
    else:
        assert verb in ('node', 'lifecycle', 'interface', 'service', 'param', 'security'), words


def check_command(words, cwd=None):
    """Check one command of a bash block (see the module); ``cwd``: where one runs."""
    while words and (re.match(r'^\w+=', words[0]) or words[0] == 'do'):
        words = words[1:]               # VAR=value before a command, a loop's body
    prog = words[0]
    if prog in SET_UP or prog.endswith('pip'):
        return
    if prog == 'bash' and len(words) > 1:
        words, prog = words[1:], words[1]
    if prog.startswith('scripts/'):
        path = os.path.join(ROOT, prog)
        assert os.path.isfile(path) and os.access(path, os.X_OK), prog
    elif os.path.basename(prog).startswith('python') and '-m' in words:
        if not words[words.index('-m') + 1].startswith('polode_ros'):
            return                                              # python3 -m pip ...
        check_python(words, cwd)
    elif prog == 'ros2':
        check_ros2(words)
    elif prog in EXECUTABLES:                                   # an installed tool
        check_python(['python', '-m', EXECUTABLES[prog].split(':')[0]] + words[1:])
    else:
        raise AssertionError(f'a command this test does not know: {" ".join(words)}')


CASES = [(page, line, info, text) for page in PAGES for info, line, text in blocks(page)]


@pytest.mark.parametrize('page, line, info, text', CASES,
                         ids=[f'{p}:{n}' for p, n, _, _ in CASES])
def test_every_code_block_of_the_docs_holds(page, line, info, text, tmp_path):
    if info == 'bash':
        for words in commands(text):
            check_command(words, tmp_path)
    elif info == 'yaml':
        yaml.safe_load(text)
    elif info.startswith('{'):                  # a directive (include, toctree): the build
        assert info in ('{include}', '{toctree}', '{eval-rst}'), info
    else:
        assert info == 'text', f'{page}:{line}: a block without its kind ({info!r})'


def test_the_checks_fail_on_what_does_not_exist(tmp_path):
    # the checks themselves: each refuses a name that is not there
    for words in (['scripts/nothing'], ['ros2', 'run', 'polode_ros', 'nothing'],
                  ['ros2', 'param', 'set', '/plant_sim', 'timing_mode', 'fast'],
                  ['ros2', 'param', 'get', '/controller', 'no_such_parameter'],
                  ['ros2', 'topic', 'echo', '/polode/nothing'],
                  ['.venv/bin/python', '-m', 'polode_ros.study', 'paper', '--no-such-option'],
                  ['.venv/bin/python', '-m', 'polode_ros.study', 'analyze', 'no_such_model'],
                  ['make', 'all']):
        with pytest.raises(AssertionError):
            check_command(words, tmp_path)


@pytest.mark.docs
def test_the_site_builds_with_warnings_as_errors(tmp_path):
    res = subprocess.run([sys.executable, '-m', 'sphinx', '-b', 'html', '-W', '--keep-going',
                          '-q', os.path.join(ROOT, 'docs'), str(tmp_path / 'html')],
                         cwd=ROOT, capture_output=True, text=True, timeout=900,
                         env=dict(os.environ, OPENBLAS_NUM_THREADS='1'))
    assert res.returncode == 0, res.stderr[-3000:]
    html = (tmp_path / 'html' / 'ros.html').read_text(encoding='utf-8')
    # the parameter tables and the topics come from their one source at the build
    for node, table in NODES.items():
        for p in table:
            assert f'<code class="docutils literal notranslate"><span class="pre">{p.name}' \
                in html, (node, p.name)
    for entry in contract.load_contract()['topics'].values():
        assert entry['name'] in html, entry['name']
    api = (tmp_path / 'html' / 'api.html').read_text(encoding='utf-8')
    assert 'polode_ros.mechanics.kernel.ros2_run' in api


def test_every_study_figure_of_the_pages_is_the_regeneration_scripts():
    # what the pages show of a study comes from docs/regenerate.py's copy of its output,
    # each with the command that wrote it: a table pasted by hand has no such folder
    sys.path.insert(0, os.path.join(ROOT, 'docs'))
    import regenerate
    shown = set()
    for page in PAGES:
        with open(os.path.join(ROOT, page), encoding='utf-8') as stream:
            # an image or an include of docs/results (not a study's own results/ folder)
            shown |= set(re.findall(r'(?:\]\(|\{include\} )results/(\w+)/', stream.read()))
    assert shown and shown <= set(regenerate.STUDIES), shown - set(regenerate.STUDIES)
    for name, (_, figures) in regenerate.STUDIES.items():
        folder = os.path.join(ROOT, 'docs', 'results', name)
        for file in ['table.md', 'source.md', *figures]:
            assert os.path.isfile(os.path.join(folder, file)), (name, file)


def test_the_api_reference_has_every_layer_of_the_package():
    sys.path.insert(0, os.path.join(ROOT, 'docs'))
    import generate
    from test_layers import ALLOWED
    listed = {layer for layer, _ in generate.LAYERS}
    # the study front door (polode_ros/study.py) is the studies' CLI, documented with them
    assert set(ALLOWED) - {'study'} == listed, set(ALLOWED) ^ listed
    for layer in listed:
        assert generate.modules(layer), layer
