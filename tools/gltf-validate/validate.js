#!/usr/bin/env node
// Validates glTF 2.0 files (.glb or .gltf, with external .bin buffers
// resolved next to the file) with the Khronos glTF validator.
//
// Usage: node validate.js FILE...
// Prints one JSON line per file: {"file", "errors", "warnings", "infos",
// "hints", "messages": [{"code", "severity", "pointer", "message"}]}
// with severity 0 = error, 1 = warning, 2 = info, 3 = hint.
// Exit status: 0 when no file has an error, 1 when some file has one,
// 2 on a usage or I/O problem.
'use strict';

const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const full = path.resolve(path.dirname(file), decodeURIComponent(uri));
        fs.readFile(full, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
      }),
  });
  const issues = report.issues;
  return {
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    hints: issues.numHints,
    messages: issues.messages.map((m) => ({
      code: m.code,
      severity: m.severity,
      pointer: m.pointer,
      message: m.message,
    })),
  };
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error('usage: node validate.js FILE...');
    process.exit(2);
  }
  let failed = false;
  for (const file of files) {
    let result;
    try {
      result = await validate(file);
    } catch (e) {
      console.error(`${file}: ${e}`);
      process.exit(2);
    }
    if (result.errors > 0) failed = true;
    console.log(JSON.stringify(result));
  }
  process.exit(failed ? 1 : 0);
}

main();
