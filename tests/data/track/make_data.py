#!/usr/bin/env python3
"""Writes the small hand-made tracker outputs the track tests read (run once; outputs are
committed). Point values follow simple formulas so that tests can check them exactly:
  OpenFace  frame f (1-based), point i: x = 300 + 2.5 i + 10 (f-1), y = 200 + 1.5 i - 5 (f-1)
  MediaPipe landmark m: x = m / 1000, y = (m % 100) / 100 (+0.01 per frame), image 640x480
  .pts      file k (0-based, natural order), point i: x = 10 i + k, y = 5 i + 2 k
  face-api  face A around (100,100), face B around (400,120); B listed first in frame 1
"""
import json, os

here = os.path.dirname(os.path.abspath(__file__))
def w(name, text):
    with open(os.path.join(here, name), "w") as f:
        f.write(text)

# ---- OpenFace 2.x FeatureExtraction CSV: ", " separator, extra columns OpenFace writes
gaze = ["gaze_0_x", "gaze_0_y", "gaze_0_z", "gaze_angle_x", "gaze_angle_y"]
pose = ["pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz"]
xs = ["x_%d" % i for i in range(68)]
ys = ["y_%d" % i for i in range(68)]
aus = ["AU01_r", "AU12_r", "AU45_c"]
def openface(header_drop=None, x_count=68, text_at=None, rows=3):
    xcols = ["x_%d" % i for i in range(x_count)]
    ycols = ["y_%d" % i for i in range(x_count)]
    header = ["frame", "face_id", "timestamp", "confidence", "success"] + gaze + pose + xcols + ycols + aus + ["my_extra"]
    if header_drop:
        header.remove(header_drop)
    lines = [", ".join(header)]
    for f in range(1, rows + 1):
        ok = 0 if f == 2 else 1
        vals = {"frame": str(f), "face_id": "0", "timestamp": "%.3f" % ((f - 1) / 25), "confidence": "0.98" if ok else "0.1",
                "success": str(ok), "my_extra": "hello"}
        for g in gaze: vals[g] = "0.1"
        vals.update({"pose_Tx": "10.5", "pose_Ty": "-3", "pose_Tz": "450", "pose_Rx": "0.1", "pose_Ry": "-0.2", "pose_Rz": "0.05"})
        for i in range(x_count):
            vals["x_%d" % i] = "%g" % (300 + 2.5 * i + 10 * (f - 1))
            vals["y_%d" % i] = "%g" % (200 + 1.5 * i - 5 * (f - 1))
        for a in aus: vals[a] = "1.5"
        if text_at and text_at[0] == f:
            vals[text_at[1]] = "abc"
        lines.append(", ".join(vals[h] for h in header))
    return "\n".join(lines) + "\n"
w("openface.csv", openface())
w("openface_missing_column.csv", openface(header_drop="y_5"))
w("openface_text_in_number.csv", openface(text_at=(3, "x_3")))
w("openface_wrong_point_count.csv", openface(x_count=66))

# ---- MediaPipe Face Landmarker results, as JSON (format in README.md)
frames = []
for f in range(2):
    lm = [{"x": m / 1000, "y": (m % 100) / 100 + 0.01 * f, "z": -0.01} for m in range(478)]
    frames.append({"frame": f, "timestamp_ms": round(f * 1000 / 30, 3), "face_landmarks": [lm],
                   "face_blendshapes": [[{"category_name": "jawOpen", "score": 0.2}]]})
frames.append({"frame": 2, "timestamp_ms": 66.667, "face_landmarks": []})
w("mediapipe.json", json.dumps({"width": 640, "height": 480, "fps": 30, "frames": frames}) + "\n")
bad = json.loads(json.dumps({"width": 640, "height": 480, "frames": frames[:1]}))
bad["frames"][0]["face_landmarks"][0] = bad["frames"][0]["face_landmarks"][0][:400]
w("mediapipe_wrong_point_count.json", json.dumps(bad) + "\n")

# ---- ibug .pts sequence (natural order: frame_2 before frame_10)
for k, name in enumerate(["frame_1.pts", "frame_2.pts", "frame_10.pts"]):
    body = "\n".join("%g %g" % (10 * i + k, 5 * i + 2 * k) for i in range(68))
    w(os.path.join("pts_seq", name), "version: 1\nn_points: 68\n{\n" + body + "\n}\n")
w("pts_list.txt", "# one .pts per line, relative to this list\npts_seq/frame_1.pts\npts_seq/frame_10.pts\n")
body = "\n".join("%g %g" % (i, i) for i in range(67))
w("pts_67_points.pts", "version: 1\nn_points: 67\n{\n" + body + "\n}\n")

# ---- face-api: JSON.stringify of detectAllFaces().withFaceLandmarks() per frame
def result(cx, cy, score):
    pos = [{"_x": cx - 40 + (i % 17) * 5, "_y": cy - 40 + (i // 17) * 20} for i in range(68)]
    return {"detection": {"_imageDims": {"_width": 640, "_height": 480}, "_score": score, "_classScore": score,
                          "_className": "", "_box": {"_x": cx - 50, "_y": cy - 50, "_width": 100, "_height": 100}},
            "landmarks": {"_imageDims": {"_width": 100, "_height": 100}, "_shift": {"_x": cx - 50, "_y": cy - 50},
                          "_positions": pos}}
fa = {"fps": 25, "width": 640, "height": 480, "frames": [
    {"frame": 0, "faces": [result(100, 100, 0.9), result(400, 120, 0.8)]},
    {"frame": 1, "faces": [result(402, 121, 0.7), result(103, 101, 0.95)]},
    {"frame": 2, "faces": [result(105, 102, 0.85)]},
]}
w("faceapi.json", json.dumps(fa, indent=1) + "\n")
