#!/usr/bin/env bash
# The README's first command: installs what is missing, builds and installs
# the package (pip install .), and runs the main job on the default input: a
# generated synthetic scene with exact ground truth, matched by segstereo and
# by OpenCV's StereoSGBM side by side (segstereo demo).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
./scripts/install_deps.sh
echo "== pip install ."
CMAKE_BUILD_PARALLEL_LEVEL="${JOBS:-$(nproc)}" "$PYTHON" -m pip install -q --disable-pip-version-check .
echo "== segstereo demo"
# Run from outside the source tree so that the installed package is imported.
cd /tmp && "$PYTHON" -m segstereo.cli demo "$@"
