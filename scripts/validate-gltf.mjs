// Validates glTF 2.0 files (.glb or .gltf with external buffers) with the
// Khronos glTF-Validator library. Exit 1 if any file has an error or a warning
// (or cannot be read); infos and hints are printed but do not fail.
//
//   node scripts/validate-gltf.mjs FILE...
import { readFile } from "node:fs/promises";
import path from "node:path";
import { validateBytes, version } from "gltf-validator";

const SEVERITY = ["error", "warning", "info", "hint"];

async function validate(file) {
  const data = new Uint8Array(await readFile(file));
  const dir = path.dirname(path.resolve(file));
  const report = await validateBytes(data, {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: async (uri) =>
      new Uint8Array(await readFile(path.resolve(dir, decodeURIComponent(uri)))),
  });
  const issues = report.issues;
  for (const m of issues.messages) {
    const where = m.pointer ?? (m.offset !== undefined ? `@${m.offset}` : "");
    console.log(`  ${SEVERITY[m.severity] ?? m.severity} ${m.code} ${where}: ${m.message}`);
  }
  const failed = issues.numErrors + issues.numWarnings > 0;
  console.log(
    `${failed ? "FAIL" : "ok"} ${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
      `${issues.numInfos} infos, ${issues.numHints} hints`,
  );
  return !failed;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: validate-gltf.mjs FILE...");
  process.exit(2);
}
console.log(`glTF-Validator ${version()}`);
let ok = true;
for (const file of files) {
  try {
    ok = (await validate(file)) && ok;
  } catch (e) {
    console.log(`FAIL ${file}: ${e}`);
    ok = false;
  }
}
process.exit(ok ? 0 : 1);
