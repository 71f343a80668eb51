#pragma once
// Tiny tracker plugins for tests, written into a folder at run time: a Node script that
// speaks the tracker protocol and misbehaves on purpose at one frame (crash, hang,
// malformed output), so that the engine's failure handling can be checked.
#include <QDir>
#include <QFile>
#include <QString>

namespace persona::test {

// Writes <root>/<name>/plugin.json and fake.js. mode: "ok", "crash", "hang" (it creates
// <root>/<name>/hanging when it starts to hang, for tests to wait on), "malformed",
// "wrong-count", "startup-crash"; failAt: the frame at which it misbehaves. Mode "no-face"
// never detects a face (only its landmark operation answers). Mode
// "two-faces" detects two faces with 4-d descriptors, listed in alternating order: a small
// one on the left (descriptor [1,0,0,0]) and a larger one on the right ([0,1,0,0]).
// Mode "mesh" speaks scheme mediapipe478: 478 points with the shape's point i at mesh index
// meshMap[i] (the others at the box centre) and a pose of rotation [0.1, 0.2, 0.3]; at frame
// failAt its landmark answer is {} (no face in the crop). The ready message echoes the init's
// settings.
inline void writeFakePlugin(const QString& root, const QString& name, const QString& mode,
                            int failAt, int protocol = 1, const QString& meshMap = {}) {
  QDir().mkpath(root + "/" + name);
  QFile manifest(root + "/" + name + "/plugin.json");
  manifest.open(QIODevice::WriteOnly);
  const bool mesh = mode == "mesh";
  manifest.write(QString(R"({"name": "%1", "kind": "tracker", "protocol": %4,
 "command": ["node", "fake.js", "%2", "%3", "%6"], "operations": ["detect", "landmarks"],
 "outputs": {"scheme": "%7", "points": %8, "descriptor": %5},
 "startup_timeout": 20, "frame_timeout": 20})")
                     .arg(name, mode)
                     .arg(failAt)
                     .arg(protocol)
                     .arg(mode == "two-faces" ? 4 : 0)
                     .arg(meshMap, mesh ? "mediapipe478" : "ibug68")
                     .arg(mesh ? 478 : 68)
                     .toUtf8());
  manifest.close();
  QFile script(root + "/" + name + "/fake.js");
  script.open(QIODevice::WriteOnly);
  script.write(R"JS('use strict';
const mode = process.argv[2], failAt = Number(process.argv[3]);
const meshMap = (process.argv[4] || '').split(',').filter((v) => v).map(Number);
// A fixed face-like shape of 68 points spanning 0.8 of the box (x, y, w, h): the engine crops
// 1.25 x the previous points, so followed faces keep their size.
function shape(x, y, w, h) {
  const out = [];
  for (let i = 0; i < 68; i++) {
    const a = 2 * Math.PI * i / 68, r = 0.5 - 0.15 * (i % 3) / 2;
    out.push(x + w * (0.5 + 0.8 * r * Math.cos(a)), y + h * (0.5 + 0.8 * r * Math.sin(a)));
  }
  return out;
}
function meshShape(x, y, w, h) {
  const s = shape(x, y, w, h), out = [];
  for (let i = 0; i < 478; i++) out.push(x + w / 2, y + h / 2);
  meshMap.forEach((m, i) => { out[2 * m] = s[2 * i]; out[2 * m + 1] = s[2 * i + 1]; });
  return out;
}
const points = (x, y, w, h) => (mode === 'mesh' ? meshShape : shape)(x, y, w, h);
const pose = mode === 'mesh' ? { pose: { rotation: [0.1, 0.2, 0.3] } } : {};
const send = (o) => process.stdout.write(JSON.stringify(o) + '\n');
function misbehave(frame) {
  if (frame !== failAt) return false;
  if (mode === 'crash') { process.stderr.write('boom at frame ' + frame + '\n'); process.exit(7); }
  if (mode === 'hang') { require('fs').writeFileSync(__dirname + '/hanging', ''); setInterval(() => {}, 1000); return true; }
  if (mode === 'malformed') { process.stdout.write('this is not json\n'); return true; }
  if (mode === 'wrong-count') { send({ frame, faces: [{ box: [0, 0, 10, 10], score: 1, points: [1, 2, 3] }] }); return true; }
  return false;
}
function handle(req, payload) {
  if (req.op === 'init') {
    if (mode === 'startup-crash') { process.stderr.write('cannot load models\n'); process.exit(5); }
    return send({ ready: true, protocol: 1, name: 'fake', version: 'fake 1', settings: req.settings });
  }
  if (misbehave(req.frame)) return;
  if (req.op === 'detect') {
    if (payload.length !== req.width * req.height * 3) return send({ frame: req.frame, error: 'bad payload size' });
    if (mode === 'two-faces') {
      const face = (x, y, s, d) => ({ box: [x, y, s, s], score: 0.9, points: shape(x, y, s, s), ...(req.descriptors ? { descriptor: d } : {}) });
      const left = face(20, 100, 80, [1, 0, 0, 0]), right = face(220, 80, 120, [0, 1, 0, 0]);
      return send({ frame: req.frame, faces: req.frame % 2 ? [left, right] : [right, left] });
    }
    if (mode === 'no-face') return send({ frame: req.frame, faces: [] });
    const s = Math.min(req.width, req.height) / 2, x = req.width / 4, y = req.height / 4;
    return send({ frame: req.frame, faces: [{ box: [x, y, s, s], score: 0.9, points: points(x, y, s, s), ...pose }] });
  }
  if (req.op === 'landmarks' && mode === 'mesh' && req.frame === failAt)
    return send({ frame: req.frame, faces: req.crops.map(() => ({})) });
  if (req.op === 'landmarks')
    return send({ frame: req.frame, faces: req.crops.map((c) => ({ points: points(0, 0, c.width, c.height), ...pose })) });
  send({ frame: req.frame, error: 'unknown op' });
}
let buf = Buffer.alloc(0), pending = null;
process.stdin.on('data', (chunk) => {
  buf = Buffer.concat([buf, chunk]);
  for (;;) {
    if (!pending) {
      const nl = buf.indexOf(10);
      if (nl < 0) return;
      pending = JSON.parse(buf.subarray(0, nl).toString());
      buf = buf.subarray(nl + 1);
    }
    const n = pending.bytes || 0;
    if (buf.length < n) return;
    const req = pending, payload = buf.subarray(0, n);
    buf = buf.subarray(n);
    pending = null;
    handle(req, payload);
  }
});
process.stdin.on('end', () => process.exit(0));
)JS");
  script.close();
}

}  // namespace persona::test
