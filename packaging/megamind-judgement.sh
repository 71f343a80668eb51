#!/usr/bin/env bash
# The real-video check of README "Real video: pose, neutral, classify-track": a model trained
# on the default synthetic database, Megamind.avi tracked by identity, and the agreement of
# `persona classify-track` with the frames a person labelled (tests/data/megamind/labels.csv),
# next to the geometric baseline and a constant guess, for the neutral rules and
# registrations; mouth open also for the classes whose training scans have the lips apart
# (judge --work). Settings are to be chosen on the tune split; the test split is held out.
#   bash packaging/megamind-judgement.sh [--persona BIN] [--work DIR]
# Reuses DIR/model.json and DIR/megamind.track.json when they exist.
set -euo pipefail
cd "$(dirname "$0")/.."
persona=build/bin/persona
work=build/megamind-judgement
while [ $# -gt 0 ]; do
  case "$1" in
    --persona) persona="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    *) echo "usage: $0 [--persona BIN] [--work DIR]" >&2; exit 2 ;;
  esac
done
video=/usr/share/doc/opencv-doc/examples/data/Megamind.avi
labels=tests/data/megamind/labels.csv
mkdir -p "$work"
if [ ! -f "$work/model.json" ]; then
  "$persona" synth --out "$work/db" --subjects 16 --seed 1 --quiet
  "$persona" prep --db "$work/db" --out "$work/work" --quiet
  "$persona" train --work "$work/work" --out "$work/model.json" --report "$work/report" --quiet
fi
if [ ! -f "$work/megamind.track.json" ]; then
  "$persona" track "$video" --out "$work/megamind.track.json" --face identity --quiet
fi
for registration in 3d 2d; do
  for neutral in auto first-second; do
    echo "== --registration $registration --neutral $neutral"
    "$persona" judge --labels "$labels" --model "$work/model.json" \
      --track "$work/megamind.track.json" --registration "$registration" --neutral "$neutral" \
      --work "$work/work"
  done
done
