#!/usr/bin/env bash
# Installs what is missing, then configures and builds Release into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
# Tracker plugins that come with a package.json install their npm dependencies, and so do the
# test tools (tests/gltf-validator: the Khronos glTF-Validator the export tests run).
for manifest in plugins/*/package-lock.json tests/*/package-lock.json; do
  [ -e "$manifest" ] || continue
  dir=$(dirname "$manifest")
  if [ ! -d "$dir/node_modules" ] || [ "$manifest" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "build: npm ci in $dir"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
cmake --preset release
cmake --build --preset release
