#!/usr/bin/env node
// Persona Studio tracker plugin (protocol 1) over @vladmandic/human, wasm backend, no canvas:
// BlazeFace detection, the 478-point face mesh (468 + 10 iris points, MediaPipe's numbering),
// head pose and 1024-d face descriptors. The engine maps the 478 points to iBUG 68 with the
// MediaPipe map it documents (outputs.scheme "mediapipe478" in plugin.json).
// stdin: newline-terminated JSON requests, each followed by `bytes` raw RGB bytes.
// stdout: one JSON line per request. Errors go to stderr and as {"frame", "error"}.
'use strict';
// The protocol's framing, shared by the bundled plugins (installed next to them).
const { send, serve } = require('../lib/protocol.js');
const fs = require('fs');
const path = require('path');
let Human;
let humanDir;
let wasmDir;
try {
  require('@tensorflow/tfjs');
  require('@tensorflow/tfjs-backend-wasm');
  // The package's export map names no sub-path Node accepts; its files sit next to its main.
  humanDir = path.dirname(path.dirname(require.resolve('@vladmandic/human')));
  const lib = require(path.join(humanDir, 'dist', 'human.node-wasm.js'));
  Human = lib.Human || lib.default;
  wasmDir = path.dirname(require.resolve('@tensorflow/tfjs-backend-wasm'));  // dist/, the .wasm files
} catch (e) {
  process.stderr.write(`human plugin: npm packages missing (${e.code || e.message}); ` +
    `run 'npm ci' in ${__dirname} (packaging/build.sh does)\n`);
  process.exit(1);
}

// Human and tfjs load models and the wasm binary with fetch(); Node's fetch does not serve
// file:// URLs, so those are read from disk here (everything stays offline).
const networkFetch = globalThis.fetch;
globalThis.fetch = async (resource, options) => {
  const url = typeof resource === 'string' ? resource : (resource && (resource.href || resource.url)) || '';
  if (!String(url).startsWith('file://')) return networkFetch(resource, options);
  const data = await fs.promises.readFile(new URL(url));
  const type = url.endsWith('.json') ? 'application/json'
    : url.endsWith('.wasm') ? 'application/wasm' : 'application/octet-stream';
  return new Response(data, { status: 200, headers: { 'Content-Type': type } });
};

const PROTOCOL = 1;
const settings = {
  min_score: 0.3,      // BlazeFace's minimum confidence
  max_faces: 5,        // faces per detection
  iris: true,          // refine eyes with the iris model (points 468-477)
  rotation: true,      // rotate the face upright before the mesh (better on tilted heads)
};
let human;

const round = (v) => Math.round(v * 1000) / 1000;
const radians = (v) => Math.round(v * 1e5) / 1e5;
const bool = (v) => v === true || v === 'true' || v === '1' || v === 1;

function config(descriptors) {
  return {
    backend: 'wasm',
    wasmPath: 'file://' + wasmDir + '/',
    modelBasePath: 'file://' + path.join(humanDir, 'models') + '/',
    debug: false,
    async: true,
    warmup: 'none',
    // No caching between calls: every request is answered from its own pixels.
    cacheSensitivity: 0,
    filter: { enabled: false },
    face: {
      enabled: true,
      detector: { enabled: true, rotation: settings.rotation, maxDetected: settings.max_faces,
        minConfidence: settings.min_score, skipFrames: 0, skipTime: 0, return: false },
      mesh: { enabled: true },
      iris: { enabled: settings.iris, skipFrames: 0, skipTime: 0 },
      description: { enabled: descriptors, skipFrames: 0, skipTime: 0 },
      emotion: { enabled: false }, antispoof: { enabled: false }, liveness: { enabled: false },
      attention: { enabled: false }, gear: { enabled: false }, ssrnet: { enabled: false },
    },
    body: { enabled: false }, hand: { enabled: false }, object: { enabled: false },
    gesture: { enabled: false }, segmentation: { enabled: false },
  };
}

async function init(request) {
  Object.assign(settings, request.settings || {});
  settings.min_score = Number(settings.min_score);
  settings.max_faces = Number(settings.max_faces);
  settings.iris = bool(settings.iris);
  settings.rotation = bool(settings.rotation);
  if (!(settings.min_score >= 0 && settings.min_score <= 1)) throw new Error('min_score must be in [0, 1]');
  if (!(settings.max_faces >= 1)) throw new Error('max_faces must be at least 1');
  human = new Human(config(true));
  await human.load();
  // Human falls back to the slow cpu backend when wasm cannot start: refuse instead.
  if (human.tf.getBackend() !== 'wasm')
    throw new Error(`the tfjs wasm backend did not start (backend '${human.tf.getBackend()}'; wasm files in ${wasmDir})`);
  // Warm up (the first inference compiles the graphs) so that the first frame is not slow.
  const warm = human.tf.zeros([1, 192, 192, 3], 'float32');
  await human.detect(warm, config(true));
  warm.dispose();
  send({ ready: true, protocol: PROTOCOL, name: 'human', version: `human ${human.version}`,
    backend: human.tf.getBackend(),
    human: human.version, tfjs: human.tf.version_core, settings });
}

// The largest face first; its 478 points (x, y in the image's pixels), pose and descriptor.
async function faces(pixels, width, height, descriptors) {
  if (pixels.length !== width * height * 3) throw new Error(`expected ${width * height * 3} bytes, got ${pixels.length}`);
  const image = human.tf.tensor4d(pixels, [1, height, width, 3], 'int32');
  try {
    const result = await human.detect(image, config(descriptors));
    if (result.error) throw new Error(String(result.error));
    return result.face.filter((f) => f.mesh && f.mesh.length >= 468)
      .sort((a, b) => b.box[2] * b.box[3] - a.box[2] * a.box[3]);
  } finally {
    image.dispose();
  }
}

function points(face) {
  const out = new Array(face.mesh.length * 2);
  face.mesh.forEach((p, i) => { out[2 * i] = round(p[0]); out[2 * i + 1] = round(p[1]); });
  return out;
}

// Human's angles in radians (face.rotation.angle: pitch about x, yaw about y, roll about z,
// signs as human gives them); the engine stores them as pose.rotation [pitch, yaw, roll].
function pose(face) {
  const a = face.rotation && face.rotation.angle;
  if (!a || ![a.pitch, a.yaw, a.roll].every(Number.isFinite)) return undefined;
  return { rotation: [radians(a.pitch), radians(a.yaw), radians(a.roll)] };
}

async function detect(request, pixels) {
  const found = await faces(pixels, request.width, request.height, !!request.descriptors);
  return { frame: request.frame, faces: found.map((f) => {
    const face = { box: f.box.map(round), score: round(f.score), points: points(f) };
    const p = pose(f);
    if (p) face.pose = p;
    if (request.descriptors && f.embedding && f.embedding.length) {
      // Unit length: human's own embeddings vary in length (5 to 13 on Megamind), which
      // would make a distance threshold depend on it. Their distances are still not on
      // face-api's scale: plugin.json's identity_threshold is human's (README, "Trackers
      // compared").
      const norm = Math.hypot(...f.embedding) || 1;
      face.descriptor = Array.from(f.embedding, (v) => Math.round(v / norm * 1e5) / 1e5);
    }
    return face;
  }) };
}

// Human has no landmark-only call: each crop is searched (BlazeFace is quick on a crop) and
// the largest face's mesh kept; a crop without a face answers {} and the engine re-detects.
async function landmarks(request, pixels) {
  const out = [];
  let offset = 0;
  for (const crop of request.crops) {
    const n = crop.width * crop.height * 3;
    if (offset + n > pixels.length) throw new Error('crop sizes exceed the payload');
    const found = await faces(pixels.subarray(offset, offset + n), crop.width, crop.height, false);
    offset += n;
    if (!found.length) { out.push({}); continue; }
    const face = { points: points(found[0]) };
    const p = pose(found[0]);
    if (p) face.pose = p;
    out.push(face);
  }
  return { frame: request.frame, faces: out };
}

serve('human', { init, detect, landmarks });
