#!/usr/bin/env bash
# A tracker calibration fitted on video (README "Tracker calibration", docs/method.md departure
# 29): renders synthetic performances of subjects that no study uses, tracks each video with
# the plugin the way `persona track` follows any video, and fits `persona calibrate-tracker`
# on those frames against the performances' true points, with a tracked scan database's photos
# beside them when --db is given.
#
#   bash packaging/video-calibration.sh [--persona BIN] [--out DIR] [--plugin NAME]
#        [--seed S] [--subjects "200 201 ..."] [--head-motion DEG] [--db DB] [--every N]
#
# Defaults: build/bin/persona, build/video-calibration, faceapi, seed 1, subjects 200-215 (the
# evaluation study draws its actors and users from 16-115 of seed 1, so none is among them),
# no head motion, every 5th frame. A performance already tracked (DIR/S.track.json) is reused;
# its video is deleted once tracked. The calibration is DIR/PLUGIN.json (with --db:
# DIR/PLUGIN-DBNAME.json).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
persona="$here/build/bin/persona"
out="$here/build/video-calibration"
plugin=faceapi
seed=1
subjects="$(seq -s ' ' 200 215)"
head_motion=0
db=""
every=5
while [[ $# -gt 0 ]]; do
  case "$1" in
    --persona) persona="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --plugin) plugin="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --subjects) subjects="$2"; shift 2 ;;
    --head-motion) head_motion="$2"; shift 2 ;;
    --db) db="$2"; shift 2 ;;
    --every) every="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "video-calibration.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

mkdir -p "$out"
args=()
for s in $subjects; do
  track="$out/$s.track.json" truth="$out/$s.truth.json"
  if [[ ! -f "$track" ]]; then
    "$persona" synth-performance --subject "$s" --seed "$seed" --head-motion "$head_motion" \
      --quiet --video "$out/$s.avi" --truth "$truth.tmp"
    mv "$truth.tmp" "$truth"
    "$persona" track "$out/$s.avi" --plugin "$plugin" --quiet --out "$track.tmp" \
      >"$out/$s.track.log" 2>&1
    mv "$track.tmp" "$track"
    rm -f "$out/$s.avi"
    echo "video-calibration: subject $s tracked ($(tail -1 "$out/$s.track.log"))"
  fi
  args+=(--performance "$track" "$truth")
done
name="$plugin"
db_arg=()
if [[ -n "$db" ]]; then
  name="$plugin-$(basename "$db")"
  db_arg=(--db "$db")
fi
"$persona" calibrate-tracker "${db_arg[@]}" "${args[@]}" --every "$every" --out "$out/$name.json"
