# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Regenerate the studies' tables and figures that the documentation pages show.

Usage::

    python docs/regenerate.py [NAME ...] [--list]

Runs each study (``python -m polode_ros.study ...``, as a user would) into a temporary
folder and copies its ``table.md`` (headings moved under the page's section) and the
figures listed here into ``docs/results/<NAME>/``, which the pages include: no table or
figure in them is pasted by hand.  With names, only those studies; ``--list`` prints them
with their commands.  Each run's command and wall time go into ``docs/results/<NAME>/
source.md`` beside its table.  The figures are this machine's where a table has timings
(a step's µs).
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(HERE, 'results')
# name: (the study's arguments, the figures the pages show)
STUDIES = {
    'paper': (['paper'], ['roll_angle.png', 'rc_dass.png', 'J33_eq.png', 'damping_DASS.png']),
    'paper_stiff': (['paper', '--study', 'study_paper_stiff'], []),
    'elemental': (['elemental'], ['elemental_trade.png', 'elemental_ic_path.png']),
    'polode_4': (['polode', '--sliders', '4'], ['4d_lqr_trajectory.png',
                                                '4d_lqr_instant_centre.png']),
    'polode_8': (['polode', '--sliders', '8'], ['8d_lqr_trajectory.png',
                                                '8d_lqr_instant_centre.png']),
    'track': (['track'], ['heatmap_comfort.png', 'roll_lane_change_80.png', 'roll_bump.png',
                          'psd_road_C_100.png']),
}


def demoted(text, levels=2):
    """Return Markdown ``text`` with every heading ``levels`` deeper (under a section)."""
    out, fence = [], False
    for line in text.split('\n'):
        if line.startswith('```'):
            fence = not fence
        if not fence and line.startswith('#'):
            line = '#' * levels + line
        out.append(line)
    return '\n'.join(out)


def regenerate(name):
    """Run study ``name`` and copy its table and figures into ``docs/results/name``."""
    args, figures = STUDIES[name]
    dest = os.path.join(OUT, name)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, '-m', 'polode_ros.study', *args, '--out', tmp]
        start = time.monotonic()
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                       env=dict(os.environ, OPENBLAS_NUM_THREADS='1', MPLBACKEND='Agg'))
        wall = time.monotonic() - start
        shutil.rmtree(dest, ignore_errors=True)
        os.makedirs(dest)
        with open(os.path.join(tmp, 'table.md'), encoding='utf-8') as stream:
            table = stream.read()
        with open(os.path.join(dest, 'table.md'), 'w', encoding='utf-8') as stream:
            stream.write(demoted(table))
        for fig in figures:
            shutil.copy(os.path.join(tmp, fig), os.path.join(dest, fig))
    line = ' '.join(['python -m polode_ros.study', *args])
    with open(os.path.join(dest, 'source.md'), 'w', encoding='utf-8') as stream:
        stream.write(f'Written by `python docs/regenerate.py {name}`: `{line}`, '
                     f'{wall:.0f} s on this machine.\n')
    return dest


def main(argv=None):
    """Regenerate the studies named (all by default)."""
    parser = argparse.ArgumentParser(prog='regenerate', description=__doc__.split('\n')[1])
    parser.add_argument('names', nargs='*', metavar='NAME', help=', '.join(STUDIES))
    parser.add_argument('--list', action='store_true')
    args = parser.parse_args(argv)
    unknown = [n for n in args.names if n not in STUDIES]
    if unknown:
        parser.error(f"no study {', '.join(unknown)} (one of {', '.join(STUDIES)})")
    if args.list:
        for name, (study, _) in STUDIES.items():
            print(f"{name}: python -m polode_ros.study {' '.join(study)}")
        return 0
    for name in args.names or STUDIES:
        print(f'{name}: {regenerate(name)}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
