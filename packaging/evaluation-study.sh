#!/usr/bin/env bash
# The style-transfer study of README.md ("Evaluation on synthetic performances"): trains a
# model on a synthetic database, then for each pair seed draws an actor and a user among the
# subjects held out of it (numbers >= the database's subject count, same generator seed),
# performs the default script with both, builds the actor's Persona, drives it with the user
# and evaluates; prints per pair the headline ratio and at the end its mean and spread.
#
#   bash packaging/evaluation-study.sh [--persona BIN] [--work DIR] [--seed S]
#        [--subjects N] [--pairs "1 2 3 ..."] [--pool P] [--tracker PLUGIN] [--drive-smooth N]
#        [--depth-subjects N] [--head-motion DEG] [--registration 2d|3d] [--shape S]
#        [--mouth-nose] [--lip-closure F] [--calibration CAL]
#
# --mouth-nose: the model is trained with train --mouth-nose (WORK/model-mouth-nose.json);
# Personas and results go to a further mouth-nose/ folder.
# --lip-closure F: the model is trained with train --augment 4 --augment-lip-closure F
# (WORK/model-lip-F.json, docs/method.md departure 27); Personas and results go to a further
# lip-F/ folder (with --mouth-nose: WORK/model-mouth-nose-lip-F.json, mouth-nose/lip-F/).
# --drive-smooth N: evaluate (drive) smooths the user's points over N frames instead of the
# tool's default (5); results then go to WORK[/tracker-PLUGIN]/drive-smooth-N/.
# --depth-subjects N: build averages the depth offsets of N database subjects instead of the
# tool's default; Personas and results then go to WORK[/tracker-PLUGIN]/depth-subjects-N/.
# --head-motion DEG: the performances turn the head (synth-performance --head-motion DEG); they,
# their Personas and results go to WORK/head-motion-DEG/ (the model is shared).
# --registration R, --shape S: build's and evaluate's (drive's) options of those names; results
# then go to a further registration-R-shape-S/ folder (Personas too).
#
# --tracker PLUGIN puts a real tracker in the loop: each performance is rendered to a video
# (synth-performance --video) and tracked by the plugin (persona track, default options); the
# actor's Persona is built from, and the user drives it with, those tracks, while the truth
# stays the generator's. Its results go to WORK/tracker-PLUGIN/ (the model is shared).
# --calibration CAL (with --tracker): each tracked track then goes through the tracker
# calibration CAL (persona calibrate-track; docs/method.md departure 29); the calibrated tracks,
# their Personas and results go to WORK/tracker-PLUGIN/calibrated-NAME/, NAME the file's name
# without .json (the raw tracks stay in WORK/tracker-PLUGIN/perf/).
#
# Pair seed k draws two distinct subjects from N .. N+P-1 (default P = 100) with Python's
# random.Random(k), so a pair is reproducible from its seed alone. Steps already done (the
# database, the work folder, the model, a performance) are reused when their output exists.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
persona="$here/build/bin/persona"
work="$here/build/evaluation-study"
seed=1
subjects=16
pairs="1 2 3 4 5 6 7 8 9 10"
pool=100
tracker=""
mouth_nose=""
lip_closure=""
drive_smooth=""
depth_subjects=""
calibration=""
head_motion=""
registration=""
shape=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --persona) persona="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --subjects) subjects="$2"; shift 2 ;;
    --pairs) pairs="$2"; shift 2 ;;
    --pool) pool="$2"; shift 2 ;;
    --tracker) tracker="$2"; shift 2 ;;
    --drive-smooth) drive_smooth="$2"; shift 2 ;;
    --depth-subjects) depth_subjects="$2"; shift 2 ;;
    --head-motion) head_motion="$2"; shift 2 ;;
    --registration) registration="$2"; shift 2 ;;
    --shape) shape="$2"; shift 2 ;;
    --mouth-nose) mouth_nose=1; shift ;;
    --lip-closure) lip_closure="$2"; shift 2 ;;
    --calibration) calibration="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "evaluation-study.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

mkdir -p "$work"
db="$work/db"; prep="$work/work"; model="$work/model.json"
train_arg=()
model_suffix=""
if [[ -n "$mouth_nose" ]]; then
  model_suffix="-mouth-nose"
  train_arg=(--mouth-nose)
fi
if [[ -n "$lip_closure" ]]; then
  model_suffix="$model_suffix-lip-$lip_closure"
  train_arg+=(--augment 4 --augment-lip-closure "$lip_closure")
fi
[[ -n "$model_suffix" ]] && model="$work/model$model_suffix.json"
[[ -f "$db/.done" ]] || { "$persona" synth --out "$db" --subjects "$subjects" --seed "$seed" --quiet && touch "$db/.done"; }
[[ -f "$prep/.done" ]] || { "$persona" prep --db "$db" --out "$prep" -j 2 --quiet && touch "$prep/.done"; }
[[ -f "$model" ]] || "$persona" train --work "$prep" --out "$model" --quiet "${train_arg[@]}"

# Where the performances (and their truth) go: the work folder, or its head-motion-DEG/.
perf_root="$work"
motion_arg=()
if [[ -n "$head_motion" ]]; then
  perf_root="$work/head-motion-$head_motion"
  motion_arg=(--head-motion "$head_motion")
fi
perform() {  # subject → track and truth of the default script (and its video, tracked)
  local s="$1"
  if [[ ! -f "$perf_root/perf/$s.truth.json" ]]; then
    mkdir -p "$perf_root/perf"
    local video=()
    [[ -n "$tracker" ]] && video=(--video "$perf_root/perf/$s.avi")
    "$persona" synth-performance --subject "$s" --seed "$seed" --quiet "${video[@]}" \
      "${motion_arg[@]}" --out-track "$perf_root/perf/$s.track.json" \
      --truth "$perf_root/perf/$s.truth.json.tmp"
    mv "$perf_root/perf/$s.truth.json.tmp" "$perf_root/perf/$s.truth.json"
  fi
  if [[ -n "$tracker" && ! -f "$tracked/perf/$s.track.json" ]]; then
    if [[ ! -f "$perf_root/perf/$s.avi" ]]; then  # performed earlier without a video
      "$persona" synth-performance --subject "$s" --seed "$seed" --quiet "${motion_arg[@]}" \
        --video "$perf_root/perf/$s.avi"
    fi
    mkdir -p "$tracked/perf"
    "$persona" track "$perf_root/perf/$s.avi" --plugin "$tracker" --quiet \
      --out "$tracked/perf/$s.track.json" >"$tracked/perf/$s.track.log" 2>&1
  fi
  if [[ -n "$calibration" && ! -f "$runs/perf/$s.track.json" ]]; then
    mkdir -p "$runs/perf"
    "$persona" calibrate-track --track "$tracked/perf/$s.track.json" --calibration "$calibration" \
      --out "$runs/perf/$s.track.json" --quiet
  fi
}

# Where this run's tracks, Personas and pairs go: the performances' folder, or its
# tracker-PLUGIN/ (the tracker's own tracks), or that folder's calibrated-NAME/.
runs="$perf_root"
[[ -n "$tracker" ]] && runs="$perf_root/tracker-$tracker"
tracked="$runs"
if [[ -n "$calibration" ]]; then
  [[ -n "$tracker" ]] || { echo "evaluation-study.sh: --calibration needs --tracker" >&2; exit 2; }
  runs="$tracked/calibrated-$(basename "$calibration" .json)"
fi
mkdir -p "$runs"
build_arg=()
face_arg=()  # build's and evaluate's
variant=""
if [[ -n "$depth_subjects" ]]; then
  variant="/depth-subjects-$depth_subjects"
  build_arg=(--depth-subjects "$depth_subjects")
fi
if [[ -n "$registration$shape" ]]; then
  variant="$variant/registration-${registration:-2d}-shape-${shape:-auto}"
  [[ -n "$registration" ]] && face_arg+=(--registration "$registration")
  [[ -n "$shape" ]] && face_arg+=(--shape "$shape")
fi
[[ -n "$mouth_nose" ]] && variant="$variant/mouth-nose"
[[ -n "$lip_closure" ]] && variant="$variant/lip-$lip_closure"
runs_personas="$runs$variant/personas"
pairs_dir="$runs$variant"
smooth_arg=()
if [[ -n "$drive_smooth" ]]; then
  pairs_dir="$pairs_dir/drive-smooth-$drive_smooth"
  smooth_arg=(--smooth "$drive_smooth")
fi
mkdir -p "$pairs_dir"
results="$pairs_dir/results.tsv"
printf 'pair_seed\tactor\tuser\tmean_ratio\tratio_of_means\taccuracy\tkeyframe_coverage\tgoal_met\tactor_own_mhd\tuser_mhd\tfloor\n' >"$results"
for k in $pairs; do
  read -r actor user < <(python3 -c "import random; r = random.Random($k); print(*r.sample(range($subjects, $subjects + $pool), 2))")
  perform "$actor"
  perform "$user"
  p="$runs_personas/$actor.persona.json"
  mkdir -p "$runs_personas"
  [[ -f "$p" ]] || "$persona" build --model "$model" --track "$runs/perf/$actor.track.json" \
    "${build_arg[@]}" "${face_arg[@]}" --out "$p" --quiet >"$p.log" 2>&1
  mkdir -p "$pairs_dir/pairs"
  out="$pairs_dir/pairs/$k-a$actor-u$user"
  "$persona" evaluate --model "$model" --persona "$p" --user-track "$runs/perf/$user.track.json" \
    --user-truth "$perf_root/perf/$user.truth.json" --actor-truth "$perf_root/perf/$actor.truth.json" \
    "${smooth_arg[@]}" "${face_arg[@]}" --out "$out" --json --quiet >"$out.summary.json"
  # The floor the track sets: the actor's own masks from its track (the actor driving its
  # own Persona) against its truth. A Persona mask is one of those, so MHD(K_P, K_A) cannot
  # fall much below this; divided by the pair's MHD(K_U, K_A) it bounds the ratio.
  "$persona" evaluate --model "$model" --persona "$p" --user-track "$runs/perf/$actor.track.json" \
    --user-truth "$perf_root/perf/$actor.truth.json" --actor-truth "$perf_root/perf/$actor.truth.json" \
    "${smooth_arg[@]}" "${face_arg[@]}" --out "$out.own" --json --quiet >"$out.own.summary.json"
  python3 - "$out.summary.json" "$k" "$actor" "$user" "$out.own.summary.json" >>"$results" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
o = j["overall"]
own = json.load(open(sys.argv[5]))["overall"]["mhd_user"]
print("\t".join([sys.argv[2], sys.argv[3], sys.argv[4], str(o["mean_ratio"]), str(o["ratio_of_means"]),
                 str(o["accuracy"]), str(j["keyframe_coverage"]), str(j["goal"]["met"]).lower(),
                 str(own), str(o["mhd_user"]), str(round(own / o["mhd_user"], 4))]))
EOF
  tail -n 1 "$results"
done

python3 - "$results" "$pairs_dir" <<'EOF'
import csv, json, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
r = [float(x["mean_ratio"]) for x in rows]
print(f"pairs {len(r)}: mean ratio {statistics.mean(r):.3f}, sd {statistics.stdev(r) if len(r) > 1 else 0:.3f}, "
      f"min {min(r):.3f}, max {max(r):.3f}; goal met in {sum(x['goal_met'] == 'true' for x in rows)} of {len(r)}")
own = [float(x["actor_own_mhd"]) for x in rows]
floor = [float(x["floor"]) for x in rows]
print(f"  the track's floor: the actor's own masks {statistics.mean(own):.3f} mm from its truth; "
      f"MHD(own, K_A) / MHD(K_U, K_A) {statistics.mean(floor):.3f}")
# This run's pairs only: the folder also holds the pairs of earlier runs with other seeds.
summaries = [f"{sys.argv[2]}/pairs/{x['pair_seed']}-a{x['actor']}-u{x['user']}.summary.json"
             for x in rows]
comp = {}
for f in summaries:
    for c in json.load(open(f))["components"]:
        comp.setdefault(c["component"], []).append(c["mean_ratio"])
for name, v in comp.items():
    print(f"  {name}: mean ratio {statistics.mean(v):.3f}, sd {statistics.stdev(v) if len(v) > 1 else 0:.3f}")
# Per class over the pairs (classes with >= 10 paired frames in a pair).
per = {}
for f in summaries:
    for c in json.load(open(f))["classes"]:
        if c["paired"] >= 10:
            per.setdefault((c["component"], c["class"]), []).append(c["mean_ratio"])
for (comp, cls), v in sorted(per.items()):
    print(f"  {comp} {cls}: mean ratio {statistics.mean(v):.3f} over {len(v)} pairs, "
          f"{sum(x >= 1 for x in v)} pairs >= 1")
EOF
