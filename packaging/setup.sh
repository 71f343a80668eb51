#!/usr/bin/env bash
# One command: install everything, build, and run the main job on built-in default data
# (`persona demo`, README.md "The main job"): a synthetic FACS scan database, its
# preprocessing and classifiers, the landmarks of Debian's Megamind.avi, the first
# character's Persona driven by the second, and a synthetic actor/user pair evaluated.
# Re-running reuses every stage whose inputs did not change (`persona demo --force` redoes all).
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/build.sh
./build/bin/persona demo --out build/demo
