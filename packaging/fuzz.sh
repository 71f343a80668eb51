#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, clang, ASan + UBSan, build-fuzz/), makes their
# seed corpora from the generator, and runs every target for SECONDS seconds (default 60).
# Fails on any crash; prints executions and coverage per target (README.md, "Fuzzing").
#
#   bash packaging/fuzz.sh [SECONDS] [TARGET...]      e.g. bash packaging/fuzz.sh 600 fuzz_bnt
#
# Environment: PERSONA_CLI (the `persona` that writes the seeds; default build/bin/persona if
# it exists, else the one of build-fuzz/), PERSONA_FUZZ_STRICT=1 (exceptions outside
# persona::Error count as crashes), FUZZ_JOBS (build jobs, default 2).
# A crashing input is kept as build-fuzz/fuzz/artifacts/<target>/crash-*; the inputs in
# tests/data/fuzz/crashes/<target>/ are run first as regression tests.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
shift || true
targets=("$@")
all=(fuzz_bnt fuzz_lm fuzz_pts fuzz_track fuzz_openface fuzz_mediapipe fuzz_faceapi fuzz_model
     fuzz_prep_result fuzz_workspace fuzz_gltf_avatar fuzz_calibration)
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")

bash packaging/install-deps.sh
cmake --preset fuzz >/dev/null
cmake --build build-fuzz --target fuzzers -j "${FUZZ_JOBS:-2}"

out=build-fuzz/fuzz
bin=build-fuzz/bin
cli=${PERSONA_CLI:-}
if [ -z "$cli" ]; then
  if [ -x build/bin/persona ]; then
    cli=build/bin/persona
  else
    cmake --build build-fuzz --target persona -j "${FUZZ_JOBS:-2}"
    cli=$bin/persona
  fi
fi

# ---------------------------------------------------------------- seed corpora
seeds=$out/seeds
stale=
[ -f "$seeds/.done" ] && [ ! "$cli" -nt "$seeds/.done" ] || stale=1
for t in "${all[@]}"; do [ -d "$seeds/$t" ] || stale=1; done  # a target added since
if [ -n "$stale" ]; then
  echo "fuzz: making seed corpora with $cli"
  rm -rf "$seeds" "$out/gen"
  gen=$out/gen
  mkdir -p "$gen"
  for t in "${all[@]}"; do mkdir -p "$seeds/$t"; done
  "$cli" synth --out "$gen/db" --subjects 2 --seed 7 >/dev/null
  "$cli" prep --db "$gen/db" --out "$gen/work" >/dev/null
  # A tiny model of each classifier kind (all subjects trained on: two are too few to hold
  # any out), whole and cut down to its smallest component.
  for kind in mlp svm; do
    "$cli" train --work "$gen/work" --out "$gen/$kind.json" --classifier "$kind" --restarts 1 \
      --max-epochs 20 --test-fraction 0 --validation-fraction 0 >/dev/null 2>&1
    cp "$gen/$kind.json" "$seeds/fuzz_model/$kind.model.json"
    "$bin/fuzz_make_seeds" shrink-model "$gen/$kind.json" "$seeds/fuzz_model/$kind.small.model.json"
  done
  # A handful of each kind of file; the .bnt grids cropped to a few cells (a full one is
  # megabytes, too big for mutation).
  n=0
  for bnt in "$gen"/db/bs001/*.bnt; do
    "$bin/fuzz_make_seeds" crop-bnt "$bnt" "$seeds/fuzz_bnt/$(basename "$bnt")" 4 3
    n=$((n + 1)); [ $n -lt 4 ] || break
  done
  for ext in lm2 lm3; do
    ls "$gen"/db/bs001/*."$ext" | head -n 4 | xargs -I{} cp {} "$seeds/fuzz_lm/"
  done
  ls "$gen"/db/bs001/*.pts | head -n 4 | xargs -I{} cp {} "$seeds/fuzz_pts/"
  cp tests/data/track/*.pts "$seeds/fuzz_pts/"
  find "$gen/work/scans" -name '*.json' | head -n 6 | xargs -I{} cp {} "$seeds/fuzz_prep_result/"
  "$bin/fuzz_make_seeds" workspace "$seeds/fuzz_workspace/review.persona-ws"
  "$bin/fuzz_make_seeds" calibration "$seeds/fuzz_calibration/faceapi.calibration.json"
  # Importer inputs (the project's test files) and the tracks `persona import` makes of them.
  cp tests/data/track/openface*.csv "$seeds/fuzz_openface/"
  cp tests/data/track/mediapipe_*.json "$seeds/fuzz_mediapipe/"
  # The JSON test files cut to one and two frames, without blanks: small inputs mutate faster.
  python3 - "$seeds" <<'PY'
import json, sys
for name, target in (("faceapi", "fuzz_faceapi"), ("mediapipe", "fuzz_mediapipe")):
    with open(f"tests/data/track/{name}.json") as f:
        whole = json.load(f)
    for n in (1, 2):
        cut = dict(whole, frames=whole["frames"][:n])
        with open(f"{sys.argv[1]}/{target}/{n}-frame.json", "w") as f:
            json.dump(cut, f, separators=(",", ":"))
PY
  # glTF files as `persona export` writes them (the standard mask, both morph modes, text and
  # binary): a Persona of a synthetic actor, driven by a user acting one class for a few frames.
  "$cli" synth-performance --subject 3 --fps 10 --out-track "$gen/actor.track.json" --quiet >/dev/null
  "$cli" build --model "$gen/mlp.json" --track "$gen/actor.track.json" --out "$gen/actor.persona.json" \
    --quiet >/dev/null
  printf '%s' '{"duration": 1.5, "fps": 4, "events": [{"class": "E_SURPRISE", "onset": 1.0,
    "apex": 1.1, "offset": 1.3, "end": 1.5, "intensity": 1.0}]}' >"$gen/short.script.json"
  "$cli" synth-performance --subject 4 --script "$gen/short.script.json" \
    --out-track "$gen/user.track.json" --quiet >/dev/null
  "$cli" drive --model "$gen/mlp.json" --persona "$gen/actor.persona.json" \
    --track "$gen/user.track.json" --out "$gen/user.keyframes.json" --quiet >/dev/null
  for morph in persona-masks per-frame; do
    for ext in gltf glb; do
      "$cli" export --persona "$gen/actor.persona.json" --keyframes "$gen/user.keyframes.json" \
        --morph "$morph" --out "$seeds/fuzz_gltf_avatar/$morph.$ext" --quiet >/dev/null
    done
  done
  "$cli" import --from openface tests/data/track/openface.csv --out "$seeds/fuzz_track/openface.json" --quiet
  "$cli" import --from mediapipe tests/data/track/mediapipe.json --out "$seeds/fuzz_track/mediapipe.json" --quiet
  "$cli" import --from faceapi tests/data/track/faceapi.json --out "$seeds/fuzz_track/faceapi.json" --quiet
  "$cli" import --from pts tests/data/track/pts_seq --out "$seeds/fuzz_track/pts.json" --quiet
  rm -rf "$gen"
  touch "$seeds/.done"
fi

# ---------------------------------------------------------------- runs
# UBSan findings abort (so libFuzzer keeps the input); leaks count as crashes.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
failed=()
printf '%-18s %8s %10s %14s %9s  %s\n' target seconds executions "cov (of edges)" features result \
  >"$out/summary.txt"
for t in "${targets[@]}"; do
  corpus=$out/corpus/$t
  artifacts=$out/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  log=$out/$t.log
  # Known crashes first: each reproducer must run clean now.
  reproducers=(tests/data/fuzz/crashes/"$t"/*)
  if [ -e "${reproducers[0]}" ]; then
    if ! "$bin/$t" -runs=1 "${reproducers[@]}" >"$out/$t.regress.log" 2>&1; then
      echo "fuzz: $t: a reproducer in tests/data/fuzz/crashes/$t still crashes (see $out/$t.regress.log)"
      grep -E 'ERROR|SUMMARY|persona-fuzz|runtime error|Assertion|Running:' "$out/$t.regress.log" |
        head -n 20 || true
      printf '%-18s %8s %10s %14s %9s  %s\n' "$t" - - - - "CRASH (reproducer)" >>"$out/summary.txt"
      failed+=("$t")
      continue
    fi
  fi
  max_len=$(find "$seeds/$t" -type f -printf '%s\n' | sort -n | tail -n 1)
  [ "${max_len:-0}" -ge 4096 ] || max_len=4096
  dict=tests/fuzz/json.dict
  case $t in fuzz_openface) dict=tests/fuzz/csv.dict ;; fuzz_bnt | fuzz_lm | fuzz_pts | fuzz_workspace) dict= ;; esac
  rc=0
  "$bin/$t" ${dict:+-dict="$dict"} -max_total_time="$seconds" -max_len="$max_len" -timeout=25 -rss_limit_mb=4096 \
    -malloc_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$corpus" "$seeds/$t" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  line=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$line")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$line")
  edges=$(sed -n 's/.*(\([0-9]*\) inline 8-bit counters).*/\1/p' "$log" | head -n 1)
  result=ok
  if [ $rc -ne 0 ]; then
    result="CRASH (rc $rc)"
    failed+=("$t")
  fi
  printf '%-18s %8s %10s %14s %9s  %s\n' "$t" "$seconds" "${execs:-?}" "${cov:-?} (${edges:-?})" \
    "${ft:-?}" "$result" | tee -a "$out/summary.txt"
  if [ $rc -ne 0 ]; then
    grep -E 'ERROR|SUMMARY|persona-fuzz|runtime error|Test unit written' "$log" | head -n 20 || true
  fi
done
echo
cat "$out/summary.txt"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (logs in $out/, crashing inputs in $out/artifacts/)"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, no crash"
