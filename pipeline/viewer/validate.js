// Validates glTF files with the Khronos glTF validator (npm gltf-validator, pinned in
// package-lock.json): `node validate.js FILE.glb …` prints each file's errors and warnings
// and exits 1 where any file has an error.
const validator = require('gltf-validator');
const fs = require('fs');
(async () => {
  let bad = 0;
  for (const f of process.argv.slice(2)) {
    const r = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)));
    console.log(`${f}: ${r.issues.numErrors} errors, ${r.issues.numWarnings} warnings`);
    for (const m of r.issues.messages.filter((m) => m.severity <= 1).slice(0, 10)) {
      console.log(`  ${m.code}: ${m.message} ${m.pointer || ''}`);
    }
    if (r.issues.numErrors > 0) bad++;
  }
  process.exit(bad ? 1 : 0);
})();
