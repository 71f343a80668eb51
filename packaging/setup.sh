#!/usr/bin/env bash
# One command: install everything, build, and run the main job on built-in default data:
# generate a synthetic FACS scan database and preprocess it into control masks.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/build.sh
out=build/demo
rm -rf "$out"
./build/bin/persona synth --out "$out/db" --subjects 6 --seed 1
./build/bin/persona prep --db "$out/db" --out "$out/work"
echo "setup: done. Database in $out/db, preprocessing results in $out/work (summary.json)."
