#!/usr/bin/env node
// Loads one .gltf or .glb with three.js's GLTFLoader (npm three, pinned in package-lock.json)
// and prints what three.js made of it as one JSON object on stdout:
//   {"meshes": [{"name", "vertices", "triangles", "morph_targets", "morph_target_names"}],
//    "animations": [{"name", "duration", "tracks": [{"name", "times", "values"}]}]}
// Node has no DOM; the loader needs little of it for these files (no images; buffers embedded,
// a .gltf's as a data URI that Node's fetch reads). Exit 0 when three.js loaded the file, 1 when
// it could not (the message on stderr).
import fs from 'node:fs';
import path from 'node:path';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// The one browser class the loader needs here: FileLoader reports the progress of fetching a
// .gltf's data-URI buffer with ProgressEvent, which Node lacks (Event, fetch, TextDecoder,
// ReadableStream it has).
if (typeof globalThis.ProgressEvent === 'undefined') {
  globalThis.ProgressEvent = class ProgressEvent extends Event {
    constructor(type, init = {}) {
      super(type);
      this.lengthComputable = Boolean(init.lengthComputable);
      this.loaded = init.loaded || 0;
      this.total = init.total || 0;
    }
  };
}

const file = process.argv[2];
if (!file) {
  console.error('usage: load.mjs FILE.gltf|FILE.glb');
  process.exit(1);
}
let bytes;
try {
  bytes = fs.readFileSync(file);
} catch (e) {
  console.error(`${file}: ${e.message}`);
  process.exit(1);
}
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
new GLTFLoader().parse(
  data,
  path.dirname(path.resolve(file)) + '/',
  (gltf) => {
    const meshes = [];
    gltf.scene.traverse((o) => {
      if (!o.isMesh) return;
      const g = o.geometry;
      const targets = g.morphAttributes.position ? g.morphAttributes.position.length : 0;
      meshes.push({
        name: o.name,
        vertices: g.attributes.position.count,
        triangles: g.index ? g.index.count / 3 : g.attributes.position.count / 3,
        morph_targets: targets,
        morph_target_names: Object.keys(o.morphTargetDictionary || {}),
      });
    });
    const animations = gltf.animations.map((a) => ({
      name: a.name,
      duration: a.duration,
      tracks: a.tracks.map((t) => ({ name: t.name, times: t.times.length, values: t.values.length })),
    }));
    process.stdout.write(JSON.stringify({ meshes, animations }) + '\n');
  },
  (error) => {
    console.error(`${file}: three.js could not load it: ${error && error.message ? error.message : error}`);
    process.exit(1);
  },
);
