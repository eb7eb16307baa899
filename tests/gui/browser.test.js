// The GUI in headless Chromium (puppeteer-core, Debian's chromium): the
// paper's workflow from the browser, with a screenshot of every screen in
// NS_GUI_OUT (docs/GUI.md shows them). Skipped (77) without node_modules.
"use strict";
const test = require("node:test");
const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");
const { execFileSync } = require("node:child_process");
const { start } = require("./server.js");

let puppeteer;
try { puppeteer = require("puppeteer-core"); } catch (e) {
  console.log("puppeteer-core is not installed (npm ci --prefix tests/gui): skipped");
  process.exit(77);
}
const NANOSTAGE = process.env.NANOSTAGE || path.resolve(__dirname, "../../build/nanostage");
const OUT = process.env.NS_GUI_OUT || path.resolve("gui-screens");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
fs.mkdirSync(OUT, { recursive: true });

test("the paper's workflow in the browser", { timeout: 600000 }, async (t) => {
  const srv = await start(NANOSTAGE);
  const profile = fs.mkdtempSync(path.join(srv.tmp, "chromium-"));
  const browser = await puppeteer.launch({ executablePath: CHROMIUM, headless: true,
    args: ["--no-sandbox", "--headless", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--user-data-dir=" + profile, "--window-size=1400,1000"] });
  t.after(async () => { await browser.close(); await srv.stop(); });
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 1000 });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("dialog", (d) => d.accept());
  const shot = (name) => page.screenshot({ path: path.join(OUT, name), fullPage: false });
  const screen = (id) => page.click(`#nav button[data-screen="${id}"]`);
  const waitText = (sel, re, timeout = 120000) => page.waitForFunction((s, r) => {
    const e = document.querySelector(s); return e && new RegExp(r).test(e.textContent);
  }, { timeout }, sel, re);

  await page.goto(srv.url);
  await page.waitForSelector("body[data-ready]");

  // Library: an entry's YAML, check state, base chain
  await page.click('.tree a[data-kind="stage"][data-name="htype_packaging_original"]');
  await waitText("#screen-library .panel-entry", "check: ok");
  const chain = await page.$eval("#screen-library .chain", (e) => e.textContent);
  assert.match(chain, /htype_packaging_original.*htype_reference/);
  await shot("library.png");

  // Stage editor: htype_reference, drive.x.dz = 5 kg shows the unit error at the field
  await screen("editor");
  await page.select("#start-from", "stage:htype_reference");
  await page.click("#load-stage");
  const dz = 'input[data-path="drive.x.dz"]';
  await page.waitForSelector(dz);
  await page.$eval(dz, (e) => e.scrollIntoView({ block: "center" }));
  await page.click(dz, { clickCount: 3 });
  await page.type(dz, "5 kg");
  await waitText('.field[data-path="drive.x.dz"] .field-error', "expected a length", 20000);
  const err = await page.$eval('.field[data-path="drive.x.dz"] .field-error', (e) => e.textContent);
  assert.match(err, /'5 kg'.*incompatible dimensions/);
  await shot("editor_unit_error.png");
  await page.click(dz, { clickCount: 3 });
  await page.type(dz, "5 mm");
  await page.waitForFunction((s) => document.querySelector(s).textContent === "", {}, '.field[data-path="drive.x.dz"] .field-error');
  await page.type("#save-name", "htype_dz5");
  await page.click("#save");
  await waitText("#screen-editor .panel-save .msg", "saved htype_dz5");
  assert.ok(fs.existsSync(path.join(srv.userdir, "stages", "htype_dz5.yaml")));
  await page.$eval("#screen-editor .panel-save", (e) => e.scrollIntoView({ block: "center" }));
  await shot("editor.png");

  // Run: htype_reference, then the saved stage; the phase table against the CLI's
  await screen("run");
  const runPanel = "#screen-run .panel-job";
  const timedRun = async (stage) => {
    await page.select(runPanel + " .job-target", stage);
    const t0 = Date.now();
    await page.click(runPanel + " .job-run");
    await page.waitForFunction((s) => { const c = document.querySelector("#screen-run .panel-phase-table h2"); return c && c.textContent.includes(": " + s + " ("); },
      { timeout: 120000 }, stage);
    await page.waitForSelector("#screen-run .phase-table table");
    return (Date.now() - t0) / 1000;
  };
  const refTime = await timedRun("htype_reference");
  const clickToTable = await timedRun("htype_dz5");
  const gui = await page.$$eval("#screen-run .phase-table tr", (rows) => rows.map((r) => [...r.children].map((c) => c.textContent)));
  const cli = execFileSync(NANOSTAGE, ["simulate", "htype_dz5", "-o", path.join(srv.tmp, "cli")],
    { env: { ...process.env, NANOSTAGE_PATH: srv.userdir } }).toString();
  const header = gui[0], ex = gui.find((r) => r[0] === "e_x [nm]");
  const col = header.indexOf("PE std");
  const cliRow = cli.split("\n").find((l) => l.startsWith("e_x [nm]")).split(/\s+/).slice(2);
  assert.strictEqual(ex[col], cliRow[col - 1], "PE std of e_x: GUI vs CLI");
  console.log(`PE std e_x: GUI ${ex[col]} nm, CLI ${cliRow[col - 1]} nm; click to table ${refTime.toFixed(2)} s (htype_reference), ${clickToTable.toFixed(2)} s (htype_dz5)`);
  fs.writeFileSync(path.join(OUT, "timing.txt"), `click "Run" to the phase table: htype_reference ${refTime.toFixed(2)} s, htype_dz5 ${clickToTable.toFixed(2)} s\n`);
  await page.waitForSelector("#screen-run .panel-series .uplot");
  // the figures' rule: e_y of the symmetric reference is round-off (< 0.01 nm), a note and no curve
  const notes = await page.$$eval("#screen-run .panel-series .floor-note", (ns) => ns.map((n) => n.textContent));
  assert.ok(notes.some((n) => /^e_y.*below 0\.01 nm \(round-off\)/.test(n)), "e_y as a round-off note: " + JSON.stringify(notes));
  await shot("run.png");
  await page.$eval("#screen-run .panel-equilibrium", (e) => e.scrollIntoView({ block: "start" }));
  await shot("run_equilibrium.png");

  // Compare with htype_reference (both runs are done; the compare screen's own run panel is the Run screen's type)
  await screen("compare");
  await page.waitForFunction(() => document.querySelectorAll("#screen-compare .panel-run-select input").length >= 2);
  const boxes = await page.$$("#screen-compare .panel-run-select input");
  await boxes[0].click(); // the reference first: htype_reference (simulate-1)
  await boxes[1].click();
  await page.click("#compare-go");
  await page.waitForSelector("#screen-compare .diff-table table");
  const diff = await page.$$eval("#screen-compare .diff-table tr", (rows) => rows.map((r) => [...r.children].map((c) => c.textContent)));
  const ref = execFileSync(NANOSTAGE, ["simulate", "htype_reference", "-o", path.join(srv.tmp, "cli_ref")]).toString()
    .split("\n").find((l) => l.startsWith("e_x [nm]")).split(/\s+/).slice(2);
  const d = diff.find((r) => r[0] === "e_x [nm]")[col];
  assert.strictEqual(d, (Number(cliRow[col - 1]) - Number(ref[col - 1])).toFixed(4), "difference of PE std e_x");
  await page.waitForSelector("#screen-compare .panel-overlay .uplot");
  await shot("compare.png");
  await page.$eval("#screen-compare .panel-overlay", (e) => e.scrollIntoView({ block: "start" }));
  await shot("compare_overlay.png");

  // Bearing: a table bearing, its curves and the Richards fit's residuals
  await screen("bearing");
  await page.select("#screen-bearing .pick", "orifice_40mm_5bar_measured");
  await page.click("#screen-bearing .pick-show");
  await waitText("#screen-bearing .panel-bearing-fit", "RMS");
  await page.waitForSelector("#screen-bearing .panel-bearing-curves .uplot");
  await shot("bearing.png");

  // Modes of htype_reference
  await screen("modes");
  await page.select("#screen-modes .panel-job .job-target", "htype_reference");
  await page.click("#screen-modes .panel-job .job-run");
  await waitText("#screen-modes .panel-text-block pre", "kinetic energy");
  await page.waitForSelector("#screen-modes .panel-frf .uplot");
  await shot("modes.png");

  // Studies: a quick bundled study, its report with figures
  await screen("studies");
  await page.select("#screen-studies .panel-job .job-target", process.env.NS_GUI_STUDY || "S0");
  await page.click("#screen-studies .panel-job .job-run");
  await page.waitForSelector("#screen-studies .report h1", { timeout: 400000 });
  await page.waitForFunction(() => [...document.querySelectorAll("#screen-studies .report img")].every((i) => i.complete && i.naturalWidth > 0));
  await shot("studies.png");
  await page.$eval("#screen-studies .report img", (e) => e.scrollIntoView({ block: "center" }));
  await shot("studies_figure.png");

  assert.deepStrictEqual(errors, [], "no script errors on the page");
});
