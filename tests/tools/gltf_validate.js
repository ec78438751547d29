// node gltf_validate.js FILE.glb — runs the Khronos glTF Validator (npm gltf-validator) on FILE
// and prints its report as one JSON line (report.issues.numErrors is what tests assert on).
// The package is looked up in $GLTF_VALIDATOR_DIR, else the project's .cache/npm (scripts/setup
// installs it there). Exit codes: 0 report printed, 1 validation crashed, 2 usage, 3 no package.
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length !== 3) {
  console.error('usage: node gltf_validate.js FILE.glb');
  process.exit(2);
}
const dir = process.env.GLTF_VALIDATOR_DIR ||
    path.join(__dirname, '..', '..', '.cache', 'npm', 'node_modules', 'gltf-validator');
let validator;
try {
  validator = require(dir);
} catch (e) {
  console.error('gltf-validator not found in ' + dir + ' (run scripts/setup)');
  process.exit(3);
}
const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 200})
    .then((report) => console.log(JSON.stringify(report)))
    .catch((e) => {
      console.error('gltf-validator failed: ' + e);
      process.exit(1);
    });
