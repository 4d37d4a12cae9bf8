// Validates a .gltf or .glb with Khronos's glTF validator and prints its issue counts and messages as
// JSON: node validate_gltf.js VALIDATOR_MODULE_DIR FILE
const fs = require('fs');
const validator = require(process.argv[2]);
const file = process.argv[3];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {uri: file, maxIssues: 1000})
    .then((report) => console.log(JSON.stringify(report.issues)))
    .catch((e) => {
      console.error(String(e));
      process.exit(1);
    });
