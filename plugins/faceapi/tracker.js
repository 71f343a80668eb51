#!/usr/bin/env node
// Persona Studio tracker plugin (protocol 1) over face-api, wasm backend, no canvas.
// stdin: newline-terminated JSON requests, each followed by `bytes` raw RGB bytes.
// stdout: one JSON line per request. Errors go to stderr and as {"frame", "error"}.
'use strict';
// The protocol's framing, shared by the bundled plugins (installed next to them).
const { send, serve } = require('../lib/protocol.js');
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

serve('faceapi', { init, detect, landmarks });
