#!/usr/bin/env bash
# Builds the Debian package from build/ with CPack, unpacks it into a temporary root
# (dpkg-deb -x, no root rights needed) and runs the packaged persona from there: synth ->
# prep -> train -> classify on two subjects, and a few frames of tracking through the
# packaged face-api and human plugins (with their shipped npm packages: no network needed).
# Usage: bash packaging/check-deb.sh [BUILD_DIR]   (default build/, built by build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[ -f "$build/CPackConfig.cmake" ] || { echo "check-deb: $build is not configured" >&2; exit 2; }

arch=$(dpkg --print-architecture)
rm -f "$build"/persona-studio_*_"$arch".deb
cpack --config "$build/CPackConfig.cmake" -G DEB
debs=("$build"/persona-studio_*_"$arch".deb)
deb=${debs[0]}
[ -f "$deb" ] || { echo "check-deb: cpack wrote no $build/persona-studio_*_$arch.deb" >&2; exit 3; }
echo "check-deb: $deb ($(du -h "$deb" | cut -f1))"
dpkg-deb --field "$deb" Package Version Architecture Section Maintainer Depends Recommends

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
root=$tmp/root
dpkg-deb -x "$deb" "$root"
persona=$root/usr/bin/persona
for f in "$persona" "$root/usr/share/persona/plugins/faceapi/plugin.json" \
         "$root/usr/share/persona/plugins/human/plugin.json" \
         "$root/usr/share/doc/persona-studio/README.md"; do
  [ -f "$f" ] || { echo "check-deb: the package lacks ${f#"$root"}" >&2; exit 3; }
done

# As a user who set nothing of ours would run it.
run() { env -u PERSONA_PLUGIN_PATH -u PERSONA_CLI "$persona" "$@"; }
work=$tmp/run
run --help >/dev/null
run synth --out "$work/db" --subjects 2 --seed 1 -q
run prep --db "$work/db" --out "$work/work" -q
# Two subjects train only with none held out for evaluation (the default 0.2 needs three).
run train --work "$work/work" --out "$work/model.json" --test-fraction 0 --restarts 1 -q
[ -s "$work/model.json" ] || { echo "check-deb: train wrote no model" >&2; exit 3; }
run classify --model "$work/model.json" --pts "$work/db/bs000/bs000_E_HAPPY_0.pts" \
  --neutral "$work/db/bs000/bs000_N_N_0.pts" >/dev/null

video=/usr/share/doc/opencv-doc/examples/data/Megamind.avi
for plugin in faceapi human; do
  run track "$video" --plugin "$plugin" --out "$work/megamind.$plugin.json" --max-frames 5 \
    --json -q > "$work/track.$plugin.json"
  python3 - "$work/track.$plugin.json" "$root/usr/share/persona/plugins/$plugin" <<'EOF'
import json, os, sys
summary = json.load(open(sys.argv[1]))
used, packaged = os.path.realpath(summary["plugin_dir"]), os.path.realpath(sys.argv[2])
if used != packaged:
    sys.exit(f"check-deb: track used the plugin in {used}, not the packaged {packaged}")
if summary["frames"] != 5 or not summary["complete"]:
    sys.exit(f"check-deb: track did not finish its 5 frames: {summary}")
EOF
done
echo "check-deb: the packaged persona ran synth, prep, train, classify and track from $deb"
