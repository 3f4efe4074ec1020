#!/usr/bin/env bash
# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
# Create the project-local virtual environment .venv with the pinned requirements, unless it
# is already there and up to date (a stamp records the hash of the requirement files and of
# this script); then the real ros2 command line and the compiled kernels.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$top/.venv"
py="${POLODE_PYTHON:-}"
if [ -z "$py" ]; then
  for cand in python3.11 python3; do
    if command -v "$cand" >/dev/null 2>&1; then py="$cand"; break; fi
  done
fi
[ -n "$py" ] || { echo "setup: error: no python3 found" >&2; exit 1; }
want="$(cat "$top/requirements.txt" "$top/constraints.txt" "$top/scripts/setup_env.sh" \
  | sha256sum | cut -d' ' -f1)"
stamp="$venv/.polode-requirements"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
echo "setup: creating $venv (pinned requirements; a few minutes the first time)" >&2
t0=$SECONDS
stage() { echo "setup: $1 ($((SECONDS - t0)) s so far)" >&2; }
stage "[1/3] the pinned packages (pip)"
"$py" -m venv "$venv"
# (pip's notes about absent local index folders of this machine's pip config are dropped)
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  -r "$top/requirements.txt" -c "$top/constraints.txt" 2>&1 | grep -v 'is ignored: it is neither' >&2 || true
[ "${PIPESTATUS[0]}" -eq 0 ] || { echo "setup: error: pip install failed" >&2; exit 1; }
# the real Jazzy command line (ros2 run/topic/param/...), for the tests and for users
stage "[2/3] the ros2 command line"
cli="$top/../shared/tools/install_ros2cli.sh"
[ -f "$cli" ] || cli="$top/scripts/vendor/install_ros2cli.sh"
bash "$cli" "$venv" >/dev/null || { echo "setup: error: installing the ros2 command line failed" >&2; exit 1; }
# the numba kernels, compiled once into the source tree's cache (the nodes then start fast)
stage "[3/3] compiling the numerical kernels (about 3 minutes the first time; a line a part)"
"$venv/bin/python" -m polode_ros.tools.precompile || { echo "setup: error: precompile failed" >&2; exit 1; }
echo "$want" > "$stamp"
stage "done"
