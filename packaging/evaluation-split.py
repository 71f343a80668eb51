#!/usr/bin/env python3
"""Where the distance of a style-transfer pair is (README, "The study": the split).

  python3 packaging/evaluation-split.py --persona BIN --model M --work DIR PAIR_DIR...

Each PAIR_DIR is a pair folder of packaging/evaluation-study.sh (WORK/pairs/K-aA-uU): the
script drives the actor's Persona with the actor's own track and with the user's track
(persona drive, default options, as evaluate does) and compares the masks with the truth:

- the floor split: the actor's own masks against its truth mask K_A, per component, as the
  symmetric modified Hausdorff distance in 3D (as evaluate), then with the mask's z replaced
  by the truth's (what x, y from the track cost) and with its x, y replaced (what depth costs);
- the choice per class: the pair's mean ratio MHD(K_P, K_A) / MHD(K_U, K_A), the floor (the
  actor's own mask at that frame in place of K_P), the best mask of the matched class (an
  oracle that knows K_A), the chosen mask with the truth's depth, and how often the user's
  class was wrong.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from collections import defaultdict

COMPONENTS = {  # points and anchor, as engine/src/learn/components.cpp
    "mouth": list(range(48, 68)),
    "right_eye": list(range(36, 42)),
    "left_eye": list(range(42, 48)),
    "right_brow": list(range(17, 22)) + [39],
    "left_brow": list(range(22, 27)) + [42],
}


def directed(a, b):
    return sum(min(math.dist(p, q) for q in b) for p in a) / len(a)


def mhd(a, b):
    return max(directed(a, b), directed(b, a))


def part(mask, comp):
    return [mask[v] for v in sorted(set(COMPONENTS[comp]))]


def mixed(xy, z):  # x, y of one mask, z of another
    return [[p[0], p[1], q[2]] for p, q in zip(xy, z)]


def drive(args, persona, track, out):
    if not os.path.exists(out):
        subprocess.run([args.persona, "drive", "--model", args.model, "--persona", persona,
                        "--track", track, "--out", out, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
    kf = json.load(open(out))
    return {(k["frame"], c["component"]): c for k in kf["keyframes"] for c in k["components"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--persona", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--work", required=True, help="the study's work folder (perf/, personas/)")
    ap.add_argument("--tracks", help="folder of the tracks (default WORK/perf)")
    ap.add_argument("--every", type=int, default=1, help="every Nth frame only (speed)")
    ap.add_argument("pairs", nargs="+")
    args = ap.parse_args()
    tracks = args.tracks or os.path.join(args.work, "perf")
    floor = defaultdict(lambda: [[], [], []])  # component: full, xy only, z only
    cls = defaultdict(lambda: defaultdict(list))
    for pdir in args.pairs:
        name = os.path.basename(pdir.rstrip("/"))
        actor, user = name.split("-a")[1].split("-u")
        ev = json.load(open(os.path.join(pdir, "evaluation.json")))
        personas = os.path.join(os.path.dirname(os.path.dirname(pdir.rstrip("/"))), "personas")
        persona = os.path.join(personas, actor + ".persona.json")
        at = json.load(open(os.path.join(args.work, "perf", actor + ".truth.json")))["frames"]
        own = drive(args, persona, os.path.join(tracks, actor + ".track.json"), pdir + ".own.kf.json")
        usr = drive(args, persona, os.path.join(tracks, user + ".track.json"), pdir + ".kf.json")
        pj = json.load(open(persona))
        masks = {(c["name"], k["label"]): [m["vertices"] for m in k["masks"]]
                 for c in pj["components"] for k in c["classes"]}
        for (f, comp), c in own.items():
            if not c["user_mask"] or f % args.every:
                continue
            ka = part(at[f]["mask"], comp)
            ko = part(c["user_mask"], comp)
            floor[comp][0].append(mhd(ko, ka))
            floor[comp][1].append(mhd(mixed(ko, ka), ka))
            floor[comp][2].append(mhd(mixed(ka, ko), ka))
        for r in ev["rows"]:
            if "ratio" not in r or r["frame"] % args.every:
                continue
            f, comp = r["frame"], r["component"]
            c = usr.get((f, comp))
            o = own.get((f, comp))
            if not c or not o or not o["user_mask"]:
                continue
            ka = part(at[f]["mask"], comp)
            d = r["mhd_user"]
            kp = part(c["mask"], comp)
            best = min(mhd(part(m, comp), ka) for m in masks[(comp, c["matched_class"])])
            s = cls[(comp, r["truth"])]
            s["ratio"].append(mhd(kp, ka) / d)
            s["floor"].append(mhd(part(o["user_mask"], comp), ka) / d)
            s["oracle"].append(best / d)
            s["true_depth"].append(mhd(mixed(kp, ka), ka) / d)
            s["wrong"].append(0.0 if r["correct"] else 1.0)
            s["masks"].append(len(masks[(comp, c["matched_class"])]))
            s["pairs"].append(name)
    print("floor split (actor's own masks vs truth, mm): component  full  xy-only  z-only  frames")
    for comp, (full, xy, z) in floor.items():
        print(f"  {comp:11s} {statistics.mean(full):.3f}  {statistics.mean(xy):.3f}  "
              f"{statistics.mean(z):.3f}  {len(full)}")
    print("per class (pooled over pairs): ratio floor oracle true-depth wrong-class masks frames "
          "pairs>=1")
    for (comp, label), s in sorted(cls.items()):
        per = defaultdict(list)
        for p, x in zip(s["pairs"], s["ratio"]):
            per[p].append(x)
        over = sum(1 for v in per.values() if len(v) >= 10 and statistics.mean(v) >= 1)
        m = {k: statistics.mean(v) for k, v in s.items() if k != "pairs"}
        print(f"  {comp:11s} {label:10s} {m['ratio']:.3f} {m['floor']:.3f} {m['oracle']:.3f} "
              f"{m['true_depth']:.3f} {m['wrong']:.2f} {m['masks']:5.1f} {len(s['ratio']):5d} {over}")


if __name__ == "__main__":
    sys.exit(main())
