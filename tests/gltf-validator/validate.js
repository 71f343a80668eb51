#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm gltf-validator) on one .gltf or .glb file and prints
// its report as one JSON object on stdout (issues.numErrors, issues.messages, info with the
// counts of meshes, morph targets, animations). Exit 0 when the file was validated, whatever
// the report says (the caller judges it); 1 when it could not be read or validated.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: validate.js FILE.gltf|FILE.glb');
  process.exit(1);
}
let bytes;
try {
  bytes = fs.readFileSync(file);
} catch (e) {
  console.error(`${file}: ${e.message}`);
  process.exit(1);
}
validator
  .validateBytes(new Uint8Array(bytes), {
    uri: path.basename(file),
    maxIssues: 100,
    // Buffers outside the file are not expected: every writer of the project embeds them.
    externalResourceFunction: (uri) => Promise.reject(`external resource ${uri} not allowed`),
  })
  .then((report) => {
    process.stdout.write(JSON.stringify(report) + '\n');
  })
  .catch((error) => {
    console.error(`${file}: ${error}`);
    process.exit(1);
  });
