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
echo "setup: creating $venv (pinned requirements; about 2 minutes the first time)" >&2
t0=$SECONDS
stage() { echo "setup: $1 ($((SECONDS - t0)) s so far)" >&2; }
stage "[1/3] the numerical core (uv; pip where uv cannot be had)"
rm -f "$stamp"
"$py" -m venv "$venv"
# the checkout on the venv's path (a .pth file, as an editable install writes), so
# `.venv/bin/python -m polode_ros.study ...` works from any folder
"$venv/bin/python" -c 'import sys, sysconfig; open(sysconfig.get_paths()["purelib"]
  + "/polode_ros_checkout.pth", "w").write(sys.argv[1] + "\n")' "$top"
# uv (pinned in constraints.txt) resolves and installs the same pins as pip in 20 to 45 s
# against pip's 78 to 123 s (measured on this project's machine); pip's notes about absent
# local index folders of this machine's pip config are dropped
quiet() { grep -v 'is ignored: it is neither' >&2 || true; }
# the packages the kernels' compile imports: installed first, so it starts while the rest
# install beside it (a test checks they are among requirements.txt's pins)
core=(numpy scipy numba PyYAML)
# the other packages and the real Jazzy command line (ros2 run/topic/param/...), for the tests
# and for users, install in the background, niced: the compile is the long part
rest_log="$(mktemp)"
if "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
     -c "$top/constraints.txt" uv 2>&1 | quiet && [ -x "$venv/bin/uv" ]; then
  # uv reads no pip config: the certificate pip is told of is uv's too
  [ -z "${PIP_CERT:-}" ] || [ -n "${SSL_CERT_FILE:-}" ] || export SSL_CERT_FILE="$PIP_CERT"
  # --compile-bytecode: this machine's environment sets PYTHONDONTWRITEBYTECODE, so a module
  # without a .pyc is compiled again at every import of every process (pip writes them at
  # install; uv only when asked)
  uvi() { "$venv/bin/uv" pip install --quiet --compile-bytecode --python "$venv/bin/python" \
            -c "$top/constraints.txt" "$@"; }
  uvi "${core[@]}" || { echo "setup: error: uv pip install failed" >&2; exit 1; }
  stage "[2/3] the other packages and the ros2 command line, in the background"
  ( nice -n 10 "$venv/bin/uv" pip install --quiet --compile-bytecode \
      --python "$venv/bin/python" -r "$top/requirements.txt" -c "$top/constraints.txt" \
    && nice -n 10 bash "$top/scripts/vendor/install_ros2cli.sh" "$venv" ) >"$rest_log" 2>&1 &
else
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    -r "$top/requirements.txt" -c "$top/constraints.txt" 2>&1 | quiet \
    || { echo "setup: error: pip install failed" >&2; exit 1; }
  stage "[2/3] the ros2 command line, in the background"
  bash "$top/scripts/vendor/install_ros2cli.sh" "$venv" >"$rest_log" 2>&1 &
fi
rest_pid=$!
# the package's own bytecode, for the same reason (a few seconds); then the numba kernels,
# compiled once into the source tree's cache (the nodes then start fast)
"$venv/bin/python" -m compileall -q "$top/polode_ros" "$top/test" >/dev/null \
  || echo "setup: the package's bytecode was not written (imports compile it each time)" >&2
stage "[3/3] compiling the numerical kernels (two workers, about 2 minutes; a line a part)"
# POLODE_DEFER_KERNELS (scripts/main, for a loop that needs none of them): parts compiled
# afterwards in the background at the lowest priority
if ! "$venv/bin/python" -m polode_ros.precompile \
     ${POLODE_DEFER_KERNELS:+--defer "$POLODE_DEFER_KERNELS"}; then
  echo "setup: error: precompile failed" >&2
  kill "$rest_pid" 2>/dev/null || true
  exit 1
fi
stage "waiting for the packages and the command line"
if ! wait "$rest_pid"; then
  echo "setup: error: installing the packages or the ros2 command line failed:" >&2
  tail -n 5 "$rest_log" >&2
  exit 1
fi
rm -f "$rest_log"
echo "$want" > "$stamp"
stage "done"
