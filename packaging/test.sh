#!/usr/bin/env bash
# One command: install everything, build, and run the whole test suite (GUI tests run
# under their own Xvfb server through xvfb-run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/build.sh
ctest --test-dir build --output-on-failure -j2 "$@"
