#!/usr/bin/env bash
# Compares tracker plugins side by side (README.md, "Trackers compared"):
#  1. point error against the generator's truth: `persona synth-performance` renders
#     subjects acting a short script (mouth, brow and eye classes) through the database's
#     photo renderer, each tracker tracks the video, and every tracked frame's 68 points are
#     compared with the noise-free truth, in % of the truth's outer-eye-corner distance
#     (median and p90 over frames of the frame's mean point error; also without the jaw
#     line, which no classifier component uses, and per region);
#  2. on Megamind.avi (following the largest face): speed (frames/s of `persona track`),
#     jitter (per frame, the mean second difference of the 68 points over three consecutive
#     tracked frames, in % of the eye-corner distance; median and p90) and agreement with
#     the hand labels of tests/data/megamind/labels.csv: mouth open when the inner-lip gap
#     (mean distance of points 61-63 to 67-65) over the eye-corner distance exceeds a
#     threshold fitted on the `tune` frames, reported on the `test` frames.
# Usage: packaging/compare-trackers.sh [--persona BIN] [--out DIR] [--trackers "faceapi human"]
#        [--subjects N] [--video FILE] [--resume]
# --resume keeps the tracks of an earlier run in DIR (a track is redone when its summary is missing).
# Prints a Markdown table and writes DIR/compare.json. Exit 3 when a step fails.
set -euo pipefail
cd "$(dirname "$0")/.."
persona=build/bin/persona
out=build/compare-trackers
trackers="faceapi human"
subjects=3
video=/usr/share/doc/opencv-doc/examples/data/Megamind.avi
resume=0
while [ $# -gt 0 ]; do
  case "$1" in
    --persona) persona=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --trackers) trackers=$2; shift 2 ;;
    --subjects) subjects=$2; shift 2 ;;
    --video) video=$2; shift 2 ;;
    --resume) resume=1; shift ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare-trackers: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$persona" ] || { echo "compare-trackers: no program $persona (build first)" >&2; exit 3; }
[ -f "$video" ] || { echo "compare-trackers: no video $video (apt-get install opencv-doc)" >&2; exit 3; }
mkdir -p "$out"

# Neutral second, then a smile, a jaw drop, brows raised, eyes closed, surprise: 7.2 s.
cat > "$out/script.json" <<'EOF'
{"fps": 25, "duration": 7.2, "events": [
  {"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.8, "end": 2.1},
  {"class": "LFAU_26", "onset": 2.2, "apex": 2.5, "offset": 3.0, "end": 3.3},
  {"class": "UFAU_1", "onset": 3.4, "apex": 3.7, "offset": 4.2, "end": 4.5},
  {"class": "UFAU_43", "onset": 4.6, "apex": 4.9, "offset": 5.4, "end": 5.7},
  {"class": "E_SURPRISE", "onset": 5.8, "apex": 6.1, "offset": 6.6, "end": 6.9}]}
EOF

fail() { echo "compare-trackers: $*" >&2; exit 3; }
for s in $(seq 1 "$subjects"); do
  [ -s "$out/synth$s.avi" ] ||
    "$persona" synth-performance --subject "$s" --script "$out/script.json" \
      --video "$out/synth$s.avi" --truth "$out/synth$s.truth.json" --quiet ||
    fail "synth-performance --subject $s failed"
done
# track NAME VIDEO PLUGIN: NAME.PLUGIN.json and its --json summary NAME.PLUGIN.summary.json.
track() {
  local summary=$out/$1.$3.summary.json
  [ "$resume" = 1 ] && [ -s "$summary" ] && return 0
  "$persona" track "$2" --plugin "$3" --out "$out/$1.$3.json" --quiet --json > "$summary.part" ||
    fail "track (plugin $3) on $2 failed"
  mv "$summary.part" "$summary"
}
for t in $trackers; do
  for s in $(seq 1 "$subjects"); do track "synth$s" "$out/synth$s.avi" "$t"; done
  track megamind "$video" "$t"
done

python3 - "$out" "$subjects" "tests/data/megamind/labels.csv" $trackers <<'EOF'
import csv, json, math, sys
out, subjects, labels_csv, trackers = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]

def quantile(v, q):
    v = sorted(v)
    if not v: return float('nan')
    x = q * (len(v) - 1); i = int(math.floor(x)); f = x - i
    return v[i] if i + 1 >= len(v) else v[i] * (1 - f) + v[i + 1] * f

def pts(frame):
    p = frame['points']; return [(p[2 * i], p[2 * i + 1]) for i in range(68)]

def dist(a, b): return math.hypot(a[0] - b[0], a[1] - b[1])
def eyes(p): return dist(p[36], p[45])
def gap(p):  # inner-lip gap over the eye-corner distance (ibug::innerLipGap / outerEyeDistance)
    return sum(dist(p[u], p[l]) for u, l in ((61, 67), (62, 66), (63, 65))) / 3 / eyes(p)

result = {}
labels = [r for r in csv.DictReader(open(labels_csv))]
for t in trackers:
    r = {}
    # 1. synthetic: error against truth
    errors, inner, found, total = [], [], 0, 0
    regions = {'jaw': range(0, 17), 'brows': range(17, 27), 'nose': range(27, 36),
               'eyes': range(36, 48), 'mouth': range(48, 68)}
    per_region = {k: [] for k in regions}
    for s in range(1, subjects + 1):
        truth = json.load(open(f'{out}/synth{s}.truth.json'))['frames']
        track = json.load(open(f'{out}/synth{s}.{t}.json'))
        total += len(truth)
        for f in track['faces'][0]['frames'] if track['faces'] else []:
            if not f['success']: continue
            tp = truth[f['index']]['landmarks_image']; p = pts(f)
            e = eyes(tp)
            d = [dist(p[i], tp[i]) / e for i in range(68)]
            if sum(d) / 68 > 0.5: continue  # not the rendered face
            found += 1; errors.append(100 * sum(d) / 68); inner.append(100 * sum(d[17:]) / 51)
            for k, idx in regions.items(): per_region[k].append(100 * sum(d[i] for i in idx) / len(idx))
    r['synth_frames'] = total; r['synth_found'] = found
    r['synth_error_median'] = quantile(errors, 0.5); r['synth_error_p90'] = quantile(errors, 0.9)
    r['synth_inner_median'] = quantile(inner, 0.5); r['synth_inner_p90'] = quantile(inner, 0.9)
    for k, v in per_region.items(): r[f'synth_{k}_median'] = quantile(v, 0.5)
    # 2. Megamind: speed, jitter, labels
    summary = json.load(open(f'{out}/megamind.{t}.summary.json'))
    r['megamind_fps'] = summary.get('fps'); r['megamind_seconds'] = summary.get('seconds')
    track = json.load(open(f'{out}/megamind.{t}.json'))
    byindex = {}
    jitter = []
    for face in track['faces']:
        fr = {f['index']: f for f in face['frames'] if f['success']}
        for i, f in fr.items(): byindex.setdefault(i, pts(f))
        for i in fr:
            if i - 1 in fr and i + 1 in fr:
                a, b, c = pts(fr[i - 1]), pts(fr[i]), pts(fr[i + 1])
                e = eyes(b)
                d = sum(math.hypot(b[k][0] - (a[k][0] + c[k][0]) / 2, b[k][1] - (a[k][1] + c[k][1]) / 2)
                        for k in range(68)) / 68 / e
                if d < 0.5: jitter.append(100 * d)  # larger: a cut, not jitter
    r['megamind_tracked'] = len(byindex); r['megamind_frames'] = track['video']['frame_count']
    r['jitter_median'] = quantile(jitter, 0.5); r['jitter_p90'] = quantile(jitter, 0.9)
    rows = {'tune': [], 'test': []}
    missing = 0
    for l in labels:
        if not l['mouth']: continue
        i = int(l['frame'])
        if i not in byindex: missing += 1; continue
        rows[l['split']].append((gap(byindex[i]), l['mouth'] == 'open'))
    best = (-1, 0)
    for g, _ in rows['tune']:
        for th in (g - 1e-9, g + 1e-9):
            acc = sum((x > th) == y for x, y in rows['tune']) / len(rows['tune'])
            if acc > best[0]: best = (acc, th)
    th = best[1]
    test = rows['test']
    r['mouth_threshold'] = th; r['mouth_tune_agreement'] = 100 * best[0]
    r['mouth_test_agreement'] = 100 * sum((x > th) == y for x, y in test) / len(test) if test else float('nan')
    r['mouth_test_frames'] = len(test); r['labelled_untracked'] = missing
    opened = [x for x, y in test if y]; closed = [x for x, y in test if not y]
    r['gap_open_median'] = quantile(opened, 0.5); r['gap_closed_median'] = quantile(closed, 0.5)
    result[t] = r

decided = [l for l in labels if l['mouth'] and l['split'] == 'test']
const = 100 * max(sum(l['mouth'] == 'open' for l in decided), sum(l['mouth'] == 'closed' for l in decided)) / len(decided)
result['constant_guess_test_agreement'] = const
json.dump(result, open(f'{out}/compare.json', 'w'), indent=1)
f = lambda v, d=1: '—' if v is None or (isinstance(v, float) and math.isnan(v)) else f'{v:.{d}f}'
print('| | ' + ' | '.join(trackers) + ' |')
print('|---|' + '---|' * len(trackers))
def row(name, fn): print(f'| {name} | ' + ' | '.join(fn(result[t]) for t in trackers) + ' |')
row('synthetic frames tracked', lambda r: f"{r['synth_found']}/{r['synth_frames']}")
row('point error, median / p90 (% eye-corner distance)', lambda r: f"{f(r['synth_error_median'])} / {f(r['synth_error_p90'])}")
row('without the jaw (points 17-67), median / p90', lambda r: f"{f(r['synth_inner_median'])} / {f(r['synth_inner_p90'])}")
row('median by region: jaw, brows, nose, eyes, mouth', lambda r: ', '.join(f(r[f'synth_{k}_median']) for k in ('jaw', 'brows', 'nose', 'eyes', 'mouth')))
row('Megamind frames tracked', lambda r: f"{r['megamind_tracked']}/{r['megamind_frames']}")
row('Megamind speed (frames/s, `persona track`)', lambda r: f(r['megamind_fps']))
row('Megamind jitter, median / p90 (% eye-corner distance)', lambda r: f"{f(r['jitter_median'], 2)} / {f(r['jitter_p90'], 2)}")
row('inner-lip gap, open / closed test frames (median)', lambda r: f"{f(r['gap_open_median'], 3)} / {f(r['gap_closed_median'], 3)}")
row('mouth open/closed: tune (fit) / test agreement (%)', lambda r: f"{f(r['mouth_tune_agreement'])} / {f(r['mouth_test_agreement'])} (n={r['mouth_test_frames']})")
print(f'\nconstant guess on the test frames: {const:.1f} %')
EOF
