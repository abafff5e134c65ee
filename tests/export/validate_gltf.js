// Validates a .glb with the Khronos glTF-Validator (tools/node_modules/gltf-validator).
// Usage: node validate_gltf.js VALIDATOR_DIR FILE.glb
// Prints the report's messages and the counts; exits 0 only with no errors and no warnings.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.join(process.argv[2], 'gltf-validator'));
const file = process.argv[3];
const bytes = new Uint8Array(fs.readFileSync(file));
validator
  .validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    externalResourceFunction: () => Promise.reject(new Error('no external resources')),
  })
  .then((report) => {
    for (const m of report.issues.messages) {
      console.log(`severity ${m.severity} ${m.code} ${m.pointer || ''}: ${m.message}`);
    }
    const i = report.issues;
    console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
    process.exit(i.numErrors === 0 && i.numWarnings === 0 ? 0 : 1);
  })
  .catch((error) => {
    console.log(`validator failed: ${error}`);
    process.exit(2);
  });
