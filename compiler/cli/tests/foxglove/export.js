// Writes each JSON schema that Foxglove publishes in `@foxglove/schemas` to OUT/<title>.json
// (e.g. OUT/foxglove.PoseInFrame.json), for `read_mcap.py --foxglove-schemas OUT`.
// Usage: node export.js OUT
const fs = require("fs");
const path = require("path");
const schemas = require("@foxglove/schemas/jsonschema");

const out = process.argv[2];
if (!out) {
  console.error("usage: node export.js OUT");
  process.exit(2);
}
fs.mkdirSync(out, { recursive: true });
let count = 0;
for (const schema of Object.values(schemas)) {
  if (schema && typeof schema.title === "string" && schema.title.startsWith("foxglove.")) {
    fs.writeFileSync(path.join(out, `${schema.title}.json`), JSON.stringify(schema));
    count += 1;
  }
}
console.log(`${count} schemas`);
