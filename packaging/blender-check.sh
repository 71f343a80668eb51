#!/usr/bin/env bash
# Imports an exported .glb or .gltf into Blender in background mode (Debian's `blender`, 3.4,
# not a dependency of the project: `apt-get install blender` to use this) and prints what
# Blender made of it as one JSON line: per mesh object its vertices, faces and shape keys
# (without the basis), and per action its F-curves, keyframes per curve and frame range.
# README.md, "Exports" ("Loading the exports elsewhere").
#
#   bash packaging/blender-check.sh FILE.glb|FILE.gltf
#
# Exit 0 when Blender imported the file, 1 when the import failed, 2 without blender or FILE.
set -euo pipefail
if [ $# -ne 1 ] || [ ! -f "$1" ]; then
  echo "usage: bash packaging/blender-check.sh FILE.glb|FILE.gltf" >&2
  exit 2
fi
command -v blender >/dev/null || {
  echo "blender-check: blender is not installed (apt-get install blender)" >&2
  exit 2
}
file=$(realpath "$1")
log=$(mktemp)
trap 'rm -f "$log"' EXIT
rc=0
blender -b --factory-startup --python-exit-code 1 --python-expr '
import bpy, json, sys
import numpy
# Debian pairs Blender 3.4 with numpy 1.24, which dropped the alias np.bool that the glTF
# importer of Blender 3.4 still uses; put it back for the importer.
if not hasattr(numpy, "bool"):
    numpy.bool = bool
path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
meshes = []
for o in bpy.data.objects:
    if o.type != "MESH":
        continue
    keys = o.data.shape_keys.key_blocks if o.data.shape_keys else []
    meshes.append({"name": o.name, "vertices": len(o.data.vertices),
                   "faces": len(o.data.polygons), "shape_keys": max(len(keys) - 1, 0)})
actions = []
for a in bpy.data.actions:
    counts = sorted({len(c.keyframe_points) for c in a.fcurves})
    actions.append({"name": a.name, "fcurves": len(a.fcurves), "keyframes_per_fcurve": counts,
                    "frame_range": [a.frame_range[0], a.frame_range[1]]})
print("BLENDER-CHECK " + json.dumps({"file": path, "blender": bpy.app.version_string,
                                     "meshes": meshes, "actions": actions}))
' -- "$file" >"$log" 2>&1 || rc=$?
if ! grep -q '^BLENDER-CHECK ' "$log"; then
  echo "blender-check: Blender could not import $file:" >&2
  grep -iE 'error|exception|traceback' "$log" | head -n 20 >&2 || tail -n 20 "$log" >&2
  exit 1
fi
sed -n 's/^BLENDER-CHECK //p' "$log"
exit "$rc"
