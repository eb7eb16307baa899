// lua/gui/vendor/ holds the pinned npm packages' files unchanged (README
// there); skipped (77) before `npm ci --prefix tests/gui`.
"use strict";
const test = require("node:test");
const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");

const mods = path.join(__dirname, "node_modules");
if (!fs.existsSync(path.join(mods, "uplot"))) {
  console.log("node_modules missing (npm ci --prefix tests/gui): skipped");
  process.exit(77);
}
const vendor = path.resolve(__dirname, "../../lua/gui/vendor");
const FILES = {
  "uPlot.iife.min.js": "uplot/dist/uPlot.iife.min.js", "uPlot.min.css": "uplot/dist/uPlot.min.css",
  "uPlot.LICENSE": "uplot/LICENSE", "markdown-it.min.js": "markdown-it/dist/markdown-it.min.js",
  "markdown-it.LICENSE": "markdown-it/LICENSE",
};

test("vendored files are the pinned packages'", () => {
  const lock = JSON.parse(fs.readFileSync(path.join(__dirname, "package-lock.json"), "utf8"));
  const readme = fs.readFileSync(path.join(vendor, "README.md"), "utf8");
  for (const pkg of ["uplot", "markdown-it"]) {
    const v = lock.packages["node_modules/" + pkg].version;
    assert.ok(readme.includes("| " + v + " |"), `vendor/README.md names ${pkg} ${v}`);
  }
  for (const [mine, theirs] of Object.entries(FILES)) {
    assert.ok(fs.readFileSync(path.join(vendor, mine)).equals(fs.readFileSync(path.join(mods, theirs))), mine);
  }
});
