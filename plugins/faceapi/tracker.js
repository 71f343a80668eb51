#!/usr/bin/env node
// Persona Studio tracker plugin (protocol 1) over face-api, wasm backend, no canvas.
// stdin: newline-terminated JSON requests, each followed by `bytes` raw RGB bytes.
// stdout: one JSON line per request. Errors go to stderr and as {"frame", "error"}.
'use strict';
const path = require('path');
let tf;
let faceapi;
try {
  tf = require('@tensorflow/tfjs');
  require('@tensorflow/tfjs-backend-wasm');
  faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
} catch (e) {
  process.stderr.write(`faceapi plugin: npm packages missing (${e.code || e.message}); ` +
    `run 'npm ci' in ${__dirname} (packaging/build.sh does)\n`);
  process.exit(1);
}

const PROTOCOL = 1;
const settings = {
  detector: 'tiny',     // tiny | ssd
  detector_size: 416,   // tiny detector input size (multiple of 32)
  min_score: 0.4,
};

function send(obj) { process.stdout.write(JSON.stringify(obj) + '\n'); }
const round = (v) => Math.round(v * 1000) / 1000;
const flat = (positions, dx = 0, dy = 0) => {
  const out = new Array(positions.length * 2);
  positions.forEach((p, i) => { out[2 * i] = round(p.x + dx); out[2 * i + 1] = round(p.y + dy); });
  return out;
};

async function init(request) {
  Object.assign(settings, request.settings || {});
  settings.detector_size = Number(settings.detector_size);
  settings.min_score = Number(settings.min_score);
  await tf.setBackend('wasm');
  await tf.ready();
  const dir = path.join(path.dirname(require.resolve('@vladmandic/face-api/package.json')), 'model');
  if (settings.detector === 'ssd') await faceapi.nets.ssdMobilenetv1.loadFromDisk(dir);
  else if (settings.detector === 'tiny') await faceapi.nets.tinyFaceDetector.loadFromDisk(dir);
  else throw new Error(`unknown detector '${settings.detector}' (tiny or ssd)`);
  await faceapi.nets.faceLandmark68Net.loadFromDisk(dir);
  await faceapi.nets.faceRecognitionNet.loadFromDisk(dir);
  // Warm up so that the first frame is not slow.
  const warm = tf.zeros([112, 112, 3], 'int32');
  await faceapi.detectFaceLandmarks(warm);
  warm.dispose();
  send({ ready: true, protocol: PROTOCOL, name: 'faceapi', version: `face-api ${faceapi.version}`,
    backend: tf.getBackend(),
    face_api: faceapi.version, tfjs: tf.version_core, settings });
}

function detectorOptions() {
  return settings.detector === 'ssd'
    ? new faceapi.SsdMobilenetv1Options({ minConfidence: settings.min_score })
    : new faceapi.TinyFaceDetectorOptions({ inputSize: settings.detector_size, scoreThreshold: settings.min_score });
}

async function detect(request, pixels) {
  const { width, height } = request;
  if (pixels.length !== width * height * 3) throw new Error(`expected ${width * height * 3} bytes, got ${pixels.length}`);
  const image = faceapi.tf.tensor3d(pixels, [height, width, 3], 'int32');
  try {
    let task = faceapi.detectAllFaces(image, detectorOptions()).withFaceLandmarks();
    const results = request.descriptors ? await task.withFaceDescriptors() : await task;
    const faces = results.map((r) => {
      const b = r.detection.box;
      const face = { box: [round(b.x), round(b.y), round(b.width), round(b.height)],
        score: round(r.detection.score), points: flat(r.landmarks.positions) };
      if (r.descriptor) face.descriptor = Array.from(r.descriptor, (v) => Math.round(v * 1e5) / 1e5);
      return face;
    });
    return { frame: request.frame, faces };
  } finally {
    image.dispose();
  }
}

async function landmarks(request, pixels) {
  const faces = [];
  let offset = 0;
  for (const crop of request.crops) {
    const n = crop.width * crop.height * 3;
    if (offset + n > pixels.length) throw new Error('crop sizes exceed the payload');
    const t = faceapi.tf.tensor3d(pixels.subarray(offset, offset + n), [crop.height, crop.width, 3], 'int32');
    offset += n;
    try {
      const lm = await faceapi.detectFaceLandmarks(t);
      faces.push({ points: flat(lm.positions) });
    } finally {
      t.dispose();
    }
  }
  return { frame: request.frame, faces };
}

// ---- framing: header line, then `bytes` bytes. Chunks are joined once per message, so a
// large frame arriving in many pipe reads costs one copy.
let chunks = [];
let total = 0;
let pending = null;   // parsed header waiting for its payload
let busy = Promise.resolve();

function joined() {
  if (chunks.length > 1) chunks = [Buffer.concat(chunks, total)];
  return chunks.length ? chunks[0] : Buffer.alloc(0);
}
function consume(n) {
  const all = joined();
  const rest = all.subarray(n);
  chunks = rest.length ? [rest] : [];
  total = rest.length;
  return all.subarray(0, n);
}

function pump() {
  for (;;) {
    if (!pending) {
      const nl = joined().indexOf(10);
      if (nl < 0) return;
      const line = consume(nl + 1).toString('utf8').trim();
      if (!line) continue;
      try { pending = JSON.parse(line); } catch (e) {
        send({ frame: -1, error: `request is not JSON: ${line.slice(0, 80)}` }); continue;
      }
      pending.bytes = pending.bytes || 0;
    }
    if (total < pending.bytes) return;
    const request = pending;
    const payload = new Uint8Array(consume(request.bytes));  // copy: the chunk may be reused
    pending = null;
    busy = busy.then(() => handle(request, payload));
  }
}

async function handle(request, payload) {
  try {
    if (request.op === 'init') await init(request);
    else if (request.op === 'detect') send(await detect(request, payload));
    else if (request.op === 'landmarks') send(await landmarks(request, payload));
    else throw new Error(`unknown operation '${request.op}'`);
  } catch (e) {
    process.stderr.write(`faceapi plugin: ${e.stack || e}\n`);
    send({ frame: request.frame === undefined ? -1 : request.frame, error: String(e.message || e) });
  }
}

process.stdin.on('data', (chunk) => { chunks.push(chunk); total += chunk.length; pump(); });
process.stdin.on('end', () => { busy.then(() => process.exit(0)); });
