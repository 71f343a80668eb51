#!/usr/bin/env bash
# The training-data study of README.md ("Scan databases from a tracker"): one synthetic
# database with Bosphorus framing, preprocessed twice (generator truth landmarks, and the
# tracker's points from `persona landmarks`), trained three times (truth; tracker; tracker
# with augmentation; a fourth with --calibration), the last report showing them side by side.
#
#   bash packaging/tracker-study.sh [--persona BIN] [--work DIR] [--subjects N] [--seed S]
#        [--plugin NAME] [--augment N] [--restarts N] [--pca-variance F] [--synth "OPTIONS"]
#        [--mouth-nose] [--calibration CAL]
#
# --mouth-nose: the three trainings use train --mouth-nose (docs/method.md departure 26); their
# models and reports are named *-mouth-nose (the database and work folders are shared).
# --calibration CAL: a fourth training on the tracker's points through the tracker calibration
# CAL (prep --calibration; fitted by persona calibrate-tracker on another database, never on
# this one: README "Tracker calibration"), in the report beside the other three.
# --pca-variance: the trainings' explained variance (default 0.995, which keeps 11 mouth
# dimensions as the thesis did; chosen on a tuning database of seed 2, README "Scan databases
# from a tracker"; `persona train`'s own default stays 0.95).
# --synth: the database's framing options (default "--crop bosphorus --head-rotation 2
# --depth-noise 0.15", the framing real scans have).
#
# Steps already done (database, tracker landmarks, work folders) are reused when their output
# exists; the trainings always run.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
persona="$here/build/bin/persona"
work="$here/build/tracker-study"
subjects=16
seed=1
plugin=faceapi
augment=4
restarts=5
pca_variance=0.995
synth_options="--crop bosphorus --head-rotation 2 --depth-noise 0.15"
mouth_nose=()
suffix=""
calibration=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --persona) persona="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --subjects) subjects="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --plugin) plugin="$2"; shift 2 ;;
    --augment) augment="$2"; shift 2 ;;
    --restarts) restarts="$2"; shift 2 ;;
    --pca-variance) pca_variance="$2"; shift 2 ;;
    --synth) synth_options="$2"; shift 2 ;;
    --mouth-nose) mouth_nose=(--mouth-nose); suffix="-mouth-nose"; shift ;;
    --calibration) calibration="$2"; shift 2 ;;
    *) echo "tracker-study: unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$work"
db="$work/db"
if [[ ! -f "$db/database.json" ]]; then
  # shellcheck disable=SC2086  # the options are words
  "$persona" synth --out "$db" --subjects "$subjects" --seed "$seed" $synth_options --quiet
fi
if ! grep -q '"complete": true' "$db/landmarks.json" 2>/dev/null; then
  # The generator's own .pts (truth plus noise) are replaced by the tracker's.
  "$persona" landmarks --db "$db" --plugin "$plugin" --overwrite --quiet
fi
[[ -f "$work/work-truth/summary.json" ]] ||
  "$persona" prep --db "$db" --out "$work/work-truth" --landmarks-from truth --quiet
[[ -f "$work/work-tracker/summary.json" ]] ||
  "$persona" prep --db "$db" --out "$work/work-tracker" --quiet
"$persona" train --work "$work/work-truth" --out "$work/truth$suffix.model.json" \
  --report "$work/report-truth$suffix" --augment 0 --label truth --restarts "$restarts" --pca-variance "$pca_variance" "${mouth_nose[@]}" --quiet
"$persona" train --work "$work/work-tracker" --out "$work/tracker$suffix.model.json" \
  --report "$work/report-tracker$suffix" --augment 0 --label tracker --restarts "$restarts" --pca-variance "$pca_variance" "${mouth_nose[@]}" --quiet
compare=(--compare "truth=$work/report-truth$suffix/report.json"
         --compare "tracker=$work/report-tracker$suffix/report.json")
if [[ -n "$calibration" ]]; then
  name="calibrated-$(basename "$calibration" .json)"
  [[ -f "$work/work-$name/summary.json" ]] ||
    "$persona" prep --db "$db" --out "$work/work-$name" --calibration "$calibration" --quiet
  "$persona" train --work "$work/work-$name" --out "$work/$name$suffix.model.json" \
    --report "$work/report-$name$suffix" --augment 0 --label "tracker, calibrated" --restarts "$restarts" --pca-variance "$pca_variance" "${mouth_nose[@]}" --quiet
  compare+=(--compare "tracker, calibrated=$work/report-$name$suffix/report.json")
fi
"$persona" train --work "$work/work-tracker" --out "$work/augmented$suffix.model.json" \
  --report "$work/report$suffix" --augment "$augment" --label "tracker + augmentation" --restarts "$restarts" --pca-variance "$pca_variance" \
  "${compare[@]}" "${mouth_nose[@]}" --quiet
echo "tracker-study: side by side in $work/report$suffix/report.html"
