#!/usr/bin/env bash
# One command: install everything, build, and run the main job on built-in default data:
# generate a synthetic FACS scan database, track its photos with face-api, preprocess it into
# control masks, train the action-unit classifiers on it, track the landmarks of Debian's
# Megamind.avi, build the first character's Persona and drive it with the second character's track.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/build.sh
out=build/demo
rm -rf "$out"
./build/bin/persona synth --out "$out/db" --subjects 16 --seed 1
# As in the thesis, the training landmarks are a tracker's points on the scan photos: face-api's
# replace the generator's .pts (README, "Scan databases from a tracker").
./build/bin/persona landmarks --db "$out/db" --overwrite
./build/bin/persona prep --db "$out/db" --out "$out/work"
./build/bin/persona train --work "$out/work" --out "$out/model.json" --report "$out/report"
video=/usr/share/doc/opencv-doc/examples/data/Megamind.avi
./build/bin/persona track "$video" --out "$out/megamind.track.json" --face identity
./build/bin/persona track-info "$out/megamind.track.json"
./build/bin/persona overlay "$out/megamind.track.json" --out "$out/overlay" --frames 120-120:1
# Method stages 2 and 3 on real video: the first character's Persona, driven by the second.
./build/bin/persona build --model "$out/model.json" --track "$out/megamind.track.json" --face 0 \
  --out "$out/actor.persona.json"
./build/bin/persona persona-info "$out/actor.persona.json"
./build/bin/persona drive --model "$out/model.json" --persona "$out/actor.persona.json" \
  --track "$out/megamind.track.json" --face 1 --out "$out/user.keyframes.json" \
  --csv "$out/user.keyframes.csv" --blend 5
echo "setup: done. In $out: db/ (synthetic scans), work/ (preprocessing, summary.json),"
echo "  model.json and report/report.html (classifiers), megamind.track.json and overlay/,"
echo "  actor.persona.json (person 1's Persona) and user.keyframes.json/.csv (person 2 driving it)."
