#!/usr/bin/env bash
# The real-video check of README "Real video: pose, neutral, classify-track": a model trained
# on the default synthetic database, Megamind.avi tracked by identity, and the agreement of
# `persona classify-track` with the frames a person labelled (tests/data/megamind/labels.csv),
# next to the geometric baseline and a constant guess, for the neutral rules and
# registrations; mouth open also for the classes whose training scans have the lips apart
# (judge --work). Settings are to be chosen on the tune split; the test split is held out.
#   bash packaging/megamind-judgement.sh [--persona BIN] [--work DIR] [--mouth-nose]
#        [--lip-closure F] [--seed S]
# Reuses DIR/model.json and DIR/megamind.track.json when they exist. --mouth-nose: the model is
# trained with train --mouth-nose, as DIR/model-mouth-nose.json (docs/method.md departure 26).
# --lip-closure F: trained with train --augment 4 --augment-lip-closure F (departure 27), as
# DIR/model-lip-F.json; --seed S: train --seed S, as DIR/model-seed-S.json; the options combine
# (DIR/model-lip-0.5-seed-2.json).
set -euo pipefail
cd "$(dirname "$0")/.."
persona=build/bin/persona
work=build/megamind-judgement
mouth_nose=""; lip_closure=""; seed=""
while [ $# -gt 0 ]; do
  case "$1" in
    --persona) persona="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --mouth-nose) mouth_nose=1; shift ;;
    --lip-closure) lip_closure="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    *)
      echo "usage: $0 [--persona BIN] [--work DIR] [--mouth-nose] [--lip-closure F] [--seed S]" >&2
      exit 2 ;;
  esac
done
# The model's name in one order whatever the order of the options, so a model is not trained
# twice under two names.
train_options=()
suffix=""
if [ -n "$mouth_nose" ]; then train_options+=(--mouth-nose); suffix="$suffix-mouth-nose"; fi
if [ -n "$lip_closure" ]; then
  train_options+=(--augment 4 --augment-lip-closure "$lip_closure"); suffix="$suffix-lip-$lip_closure"
fi
if [ -n "$seed" ]; then train_options+=(--seed "$seed"); suffix="$suffix-seed-$seed"; fi
model_name="model$suffix.json"
report_name="report$suffix"
video=/usr/share/doc/opencv-doc/examples/data/Megamind.avi
labels=tests/data/megamind/labels.csv
mkdir -p "$work"
if [ ! -f "$work/$model_name" ]; then
  [ -f "$work/db/database.json" ] || "$persona" synth --out "$work/db" --subjects 16 --seed 1 --quiet
  [ -f "$work/work/summary.json" ] || "$persona" prep --db "$work/db" --out "$work/work" --quiet
  "$persona" train --work "$work/work" --out "$work/$model_name" \
    --report "$work/$report_name" "${train_options[@]}" --quiet
fi
if [ ! -f "$work/megamind.track.json" ]; then
  "$persona" track "$video" --out "$work/megamind.track.json" --face identity --quiet
fi
for registration in 3d 2d; do
  for neutral in auto first-second; do
    echo "== --registration $registration --neutral $neutral"
    "$persona" judge --labels "$labels" --model "$work/$model_name" \
      --track "$work/megamind.track.json" --registration "$registration" --neutral "$neutral" \
      --work "$work/work"
  done
done
