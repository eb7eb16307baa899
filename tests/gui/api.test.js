// The GUI server's API over loopback (node's http client, so the tests set
// Host and Origin themselves): every endpoint, the security cases of
// docs/GUI.md (token, DNS rebinding, traversal, symlinks, bodies, types),
// failing and cancelled runs, the run bound, Ctrl-C.
"use strict";
const test = require("node:test");
const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");
const http = require("node:http");
const { execFileSync, spawnSync } = require("node:child_process");
const { start } = require("./server.js");

const NANOSTAGE = process.env.NANOSTAGE || path.resolve(__dirname, "../../build/nanostage");

// one request; opts: method, headers (Host defaults to the server's), body, token (false: none)
function request(srv, urlPath, opts = {}) {
  const headers = { Host: "127.0.0.1:" + srv.port, ...(opts.headers || {}) };
  if (opts.token !== false) headers["X-Nanostage-Token"] = opts.token || srv.token;
  let body = opts.body;
  if (body !== undefined && typeof body !== "string" && !Buffer.isBuffer(body)) body = JSON.stringify(body);
  if (body !== undefined && !headers["Content-Type"]) headers["Content-Type"] = "application/json";
  return new Promise((resolve, reject) => {
    const req = http.request({ host: "127.0.0.1", port: srv.port, path: urlPath, method: opts.method || (body !== undefined ? "POST" : "GET"),
      headers, setHost: false }, (res) => {
      const chunks = [];
      res.on("data", (c) => chunks.push(c));
      res.on("end", () => {
        const text = Buffer.concat(chunks).toString();
        let json = null;
        try { json = JSON.parse(text); } catch (e) { /* not JSON */ }
        resolve({ status: res.statusCode, headers: res.headers, text, json });
      });
    });
    req.on("error", reject);
    if (body !== undefined) req.write(body);
    req.end();
  });
}

// polls a job until it is no longer queued or running
async function finish(srv, id, timeout = 300000) {
  const t0 = Date.now();
  for (;;) {
    const j = (await request(srv, "/api/jobs")).json.jobs.find((x) => x.id === id);
    if (j.state !== "queued" && j.state !== "running") return j;
    if (Date.now() - t0 > timeout) throw new Error("job " + id + " did not finish");
    await new Promise((r) => setTimeout(r, 100));
  }
}

const children = (pid) => {
  const r = spawnSync("ps", ["--ppid", String(pid), "-o", "pid=,stat="]);
  return r.stdout.toString().trim().split("\n").filter(Boolean);
};

test("the GUI server", { timeout: 600000 }, async (t) => {
  const srv = await start(NANOSTAGE, ["--max-runs", "1"]);
  t.after(() => srv.proc.exitCode === null && srv.proc.kill("SIGKILL"));

  await t.test("token: missing or wrong is 403, everywhere", async () => {
    for (const p of ["/", "/api/library", "/api/spec", "/assets/app.js", "/api/jobs", "/nonexistent"]) {
      assert.strictEqual((await request(srv, p, { token: false })).status, 403, p);
      assert.strictEqual((await request(srv, p, { token: "0".repeat(32) })).status, 403, p);
    }
    assert.strictEqual((await request(srv, "/api/library?token=" + srv.token, { token: false })).status, 200);
    const page = await request(srv, "/?token=" + srv.token, { token: false });
    assert.strictEqual(page.status, 200);
    assert.ok(page.text.includes(srv.token), "the page carries the token");
    assert.match(page.headers["content-security-policy"], /default-src 'self'/);
  });

  await t.test("Host and Origin: DNS rebinding refused", async () => {
    assert.strictEqual((await request(srv, "/api/library", { headers: { Host: "evil.example:" + srv.port } })).status, 403);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Host: "127.0.0.1:1" } })).status, 403);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Host: "" } })).status, 403);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Origin: "http://evil.example" } })).status, 403);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Origin: "null" } })).status, 403);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Host: "localhost:" + srv.port, Origin: "http://localhost:" + srv.port } })).status, 200);
    assert.strictEqual((await request(srv, "/api/library", { headers: { Origin: "http://127.0.0.1:" + srv.port } })).status, 200);
  });

  await t.test("the spec, the library, an entry, a stage", async () => {
    const spec = (await request(srv, "/api/spec")).json;
    assert.deepStrictEqual(spec.screens.map((s) => s.id), ["library", "editor", "run", "compare", "bearing", "modes", "studies"]);
    assert.ok(spec.forms.htype.properties.drive.properties.x.properties.dz, "the htype form has drive.x.dz");
    const lib = (await request(srv, "/api/library")).json;
    assert.ok(lib.kinds.stage.some((s) => s.name === "htype_reference"));
    const e = (await request(srv, "/api/entry?kind=stage&name=htype_packaging_original")).json;
    assert.deepStrictEqual(e.base_chain, ["htype_packaging_original", "htype_reference"]);
    assert.strictEqual(e.ok, true);
    assert.match(e.yaml, /name: htype_packaging_original/);
    const st = (await request(srv, "/api/stage?name=htype_packaging_original")).json;
    assert.strictEqual(st.template, "htype");
    assert.strictEqual(st.values["drive.x.dz"], "-17.8 mm");
    assert.strictEqual((await request(srv, "/api/stage?name=nope")).status, 404);
    assert.strictEqual((await request(srv, "/api/entry?kind=stage&name=nope")).status, 404);
  });

  await t.test("paths: .., absolute, URL-encoded, symlinks", async () => {
    const bad = ["/assets/../nanostage/gui.lua", "/assets/%2e%2e/nanostage/gui.lua", "/assets/..%2fnanostage%2fgui.lua",
      "/assets/vendor/../../nanostage/gui.lua", "/assets//etc/passwd", "/assets/%2fetc%2fpasswd", "/assets/vendor/%2e%2e%2f%2e%2e%2fapp.js",
      "/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd"];
    for (const p of bad) {
      const r = await request(srv, p);
      assert.ok(r.status === 404 || r.status === 400, p + " -> " + r.status);
      assert.ok(!r.text.includes("root:") && !r.text.includes("local M"), p + " leaked a file");
    }
    for (const q of ["kind=stage&name=../../etc/passwd", "kind=stage&name=%2e%2e%2fhtype_reference", "kind=../stage&name=x",
      "kind=stage&name=/etc/passwd", "kind=stage&name=htype_reference%00"]) {
      assert.strictEqual((await request(srv, "/api/entry?" + q)).status, 400, q);
    }
    // a user-library symlink to a YAML file outside the library: indexed, never read
    const outside = path.join(srv.tmp, "outside");
    fs.mkdirSync(outside);
    fs.writeFileSync(path.join(outside, "secret.yaml"), "kind: stage\nname: secret\nbase: htype_reference\n# SECRET\n");
    fs.mkdirSync(path.join(srv.userdir, "stages"), { recursive: true });
    fs.symlinkSync(path.join(outside, "secret.yaml"), path.join(srv.userdir, "stages", "secret.yaml"));
    // (the index is rescanned after a save)
    await request(srv, "/api/save", { body: { name: "rescan", base: "htype_reference", changes: {} } });
    const r = await request(srv, "/api/entry?kind=stage&name=secret");
    assert.strictEqual(r.status, 403);
    assert.ok(!r.text.includes("SECRET"));
  });

  await t.test("bodies: huge, garbage JSON, wrong types, not JSON", async () => {
    const huge = await request(srv, "/api/check", { body: "{\"a\":\"" + "x".repeat(2 << 20) + "\"}" });
    assert.strictEqual(huge.status, 413);
    for (const body of ["{", "nul", "[1,2", "\u0000\u0001", "{\"name\": }"]) {
      const r = await request(srv, "/api/check", { body });
      assert.strictEqual(r.status, 400, body);
      assert.match(r.json.error, /expected a JSON object/);
    }
    assert.strictEqual((await request(srv, "/api/check", { body: "[1, 2]" })).status, 400);
    const types = await request(srv, "/api/check", { body: { name: 5, base: ["x"], changes: "drive" } });
    assert.strictEqual(types.json.ok, false);
    assert.deepStrictEqual(types.json.problems.map((p) => p.path).sort(), ["base", "changes", "name"]);
    const vals = await request(srv, "/api/check", { body: { name: "x", base: "htype_reference", changes: {
      "drive.x.dz": { a: 1 }, "drive..dz": "1 mm", "beam.mass": "5 kg\nkind: evil", "beam.com_z": "{a: 1}" } } });
    assert.deepStrictEqual(vals.json.problems.map((p) => p.path).sort(), ["beam.com_z", "beam.mass", "drive..dz", "drive.x.dz"]);
    assert.strictEqual((await request(srv, "/api/check", { body: "{}", headers: { "Content-Type": "text/plain" } })).status, 415);
    assert.strictEqual((await request(srv, "/api/jobs", { method: "DELETE" })).status, 405);
    assert.strictEqual((await request(srv, "/api/jobs", { body: { kind: "shell", target: "x" } })).status, 400);
    assert.strictEqual((await request(srv, "/api/jobs", { body: { kind: "simulate", target: "../x" } })).status, 400);
    assert.strictEqual((await request(srv, "/api/jobs", { body: { kind: "simulate", code: "os.exit()" } })).status, 400);
  });

  await t.test("check: every field's problem, with check's messages", async () => {
    const r = (await request(srv, "/api/check", { body: { name: "t1", base: "htype_reference",
      changes: { "drive.x.dz": "5 kg", "beam.mass": "0.3", "drive.x.stattor": "ground", "bb_v.preload": "-3 N", "drive.x.motor": "ironles_x" } } })).json;
    const by = Object.fromEntries(r.problems.map((p) => [p.path, p.message]));
    assert.match(by["drive.x.dz"], /expected a length .*'5 kg'.*incompatible dimensions/);
    assert.match(by["beam.mass"], /bare number/);
    assert.match(by["drive.x.stattor"] || by["drive.x"], /did you mean 'stator'/);
    assert.match(by["bb_v.preload"], /-3 N|range|below|at least/);
    assert.match(by["drive.x.motor"], /ironless_x/);
    // the same problems as `nanostage check` on the YAML the GUI shows
    const file = path.join(srv.tmp, "t1.yaml");
    fs.writeFileSync(file, r.yaml);
    const cli = spawnSync(NANOSTAGE, ["check", file]).stderr.toString();
    const plain = (m) => m.replace(/; searched: .*$/, "");
    for (const p of r.problems) assert.ok(cli.includes(plain(p.message)), "check says: " + p.message);
  });

  await t.test("save: user library only, atomic, no overwrite without confirmation", async () => {
    const body = { name: "gui_saved", base: "htype_reference", changes: { "drive.x.dz": "5 mm" } };
    const r1 = await request(srv, "/api/save", { body });
    assert.strictEqual(r1.status, 200);
    const file = path.join(srv.userdir, "stages", "gui_saved.yaml");
    assert.match(fs.readFileSync(file, "utf8"), /base: htype_reference\nparams:\n  drive:\n    x:\n      dz: 5 mm\n/);
    const r2 = await request(srv, "/api/save", { body: { ...body, changes: { "drive.x.dz": "6 mm" } } });
    assert.strictEqual(r2.status, 409);
    assert.match(fs.readFileSync(file, "utf8"), /dz: 5 mm/);
    const r3 = await request(srv, "/api/save", { body: { ...body, changes: { "drive.x.dz": "6 mm" }, overwrite: true } });
    assert.strictEqual(r3.status, 200);
    assert.match(fs.readFileSync(file, "utf8"), /dz: 6 mm/);
    const bundled = await request(srv, "/api/save", { body: { name: "htype_reference", base: "htype_reference", changes: {}, overwrite: true } });
    assert.strictEqual(bundled.status, 409);
    const invalid = await request(srv, "/api/save", { body: { name: "bad", base: "htype_reference", changes: { "drive.x.dz": "5 kg" } } });
    assert.strictEqual(invalid.status, 422);
    assert.ok(!fs.existsSync(path.join(srv.userdir, "stages", "bad.yaml")));
    assert.deepStrictEqual(fs.readdirSync(path.join(srv.userdir, "stages")).filter((n) => n.includes(".tmp")), []);
  });

  let runId;
  await t.test("simulate: events, result, files, compare", async () => {
    const r = await request(srv, "/api/jobs", { body: { kind: "simulate", target: "gui_saved" } });
    assert.strictEqual(r.status, 200);
    runId = r.json.id;
    const events = await request(srv, "/api/events?id=" + runId);
    assert.match(events.headers["content-type"], /text\/event-stream/);
    assert.match(events.text, /event: end\ndata: \{[^\n]*"state":"done"/);
    const res = (await request(srv, "/api/result?id=" + runId)).json;
    const cli = execFileSync(NANOSTAGE, ["simulate", "gui_saved", "-o", path.join(srv.tmp, "cli")],
      { env: { ...process.env, NANOSTAGE_PATH: srv.userdir } }).toString();
    assert.strictEqual(res.text, cli.split("\n").slice(0, res.rows.length + 1).join("\n"), "the terminal's table");
    const csv = await request(srv, "/api/file?id=" + runId + "&name=timeseries.csv&download=1");
    assert.strictEqual(csv.status, 200);
    assert.match(csv.headers["content-disposition"], /attachment; filename="timeseries.csv"/);
    assert.strictEqual(csv.text, fs.readFileSync(path.join(srv.tmp, "cli", "timeseries.csv"), "utf8"));
    const sum = await request(srv, "/api/file?id=" + runId + "&name=summary.json");
    assert.strictEqual(sum.json.stage, "gui_saved");
    for (const n of ["result.json", "../../etc/passwd", "/etc/passwd", "progress.json", "%2e%2e%2fsummary.json"]) {
      assert.ok([400, 404].includes((await request(srv, "/api/file?id=" + runId + "&name=" + n)).status), n);
    }
    // a file of the run directory replaced by a symlink to outside: refused
    const dir = path.join(srv.rundir, "jobs", runId);
    fs.renameSync(path.join(dir, "summary.json"), path.join(dir, "summary.orig"));
    fs.symlinkSync("/etc/passwd", path.join(dir, "summary.json"));
    const leak = await request(srv, "/api/file?id=" + runId + "&name=summary.json");
    assert.strictEqual(leak.status, 404);
    assert.ok(!leak.text.includes("root:"));
    assert.strictEqual((await request(srv, "/api/result?id=nope")).status, 404);
    assert.strictEqual((await request(srv, "/api/result?id=../x")).status, 400);

    const r2 = await request(srv, "/api/jobs", { body: { kind: "simulate", target: "htype_reference" } });
    await finish(srv, r2.json.id);
    const cmp = await request(srv, "/api/compare?ids=" + r2.json.id + "," + runId);
    assert.strictEqual(cmp.status, 200);
    const a = cmp.json.runs[0].rows[0], b = cmp.json.runs[1].rows[0], d = cmp.json.diff[0].rows[0];
    for (let j = 1; j < a.length; j++) assert.strictEqual(d[j], (Number(b[j]) - Number(a[j])).toFixed(4));
    assert.strictEqual((await request(srv, "/api/compare?ids=" + runId)).status, 400);
    assert.strictEqual((await request(srv, "/api/compare?ids=a,b,c,d,e")).status, 400);
  });

  await t.test("a failing run: the terminal's message, the server lives on", async () => {
    // `check` (and so the editor) refuses it; a user can still write it into the library
    const bad = { name: "too_heavy", base: "htype_reference", changes: { "bb_v.preload": "5000 N" } };
    const refused = await request(srv, "/api/save", { body: bad });
    assert.strictEqual(refused.status, 422);
    assert.match(refused.json.problems[0].message, /too weak/);
    fs.writeFileSync(path.join(srv.userdir, "stages", "too_heavy.yaml"),
      "kind: stage\nname: too_heavy\nbase: htype_reference\nparams:\n  bb_v:\n    preload: 5000 N\n");
    await request(srv, "/api/save", { body: { name: "rescan2", base: "htype_reference", changes: {} } });
    const r = await request(srv, "/api/jobs", { body: { kind: "simulate", target: "too_heavy" } });
    const j = await finish(srv, r.json.id);
    assert.strictEqual(j.state, "failed");
    const cli = spawnSync(NANOSTAGE, ["simulate", "too_heavy", "-o", path.join(srv.tmp, "heavy")],
      { env: { ...process.env, NANOSTAGE_PATH: srv.userdir } });
    assert.strictEqual(cli.status, 1);
    assert.strictEqual("nanostage: " + j.message + "\n", cli.stderr.toString());
    assert.strictEqual((await request(srv, "/api/library")).status, 200);
  });

  await t.test("bounded runs, cancel, a client leaving mid-stream: no zombies", async () => {
    const a = (await request(srv, "/api/jobs", { body: { kind: "study", target: "S1", quick: true } })).json;
    const b = (await request(srv, "/api/jobs", { body: { kind: "simulate", target: "htype_reference" } })).json;
    assert.strictEqual(a.state, "running");
    assert.strictEqual(b.state, "queued", "--max-runs 1: the second waits");
    // a client that opens the event stream and leaves
    await new Promise((resolve) => {
      const req = http.get({ host: "127.0.0.1", port: srv.port, path: "/api/events?id=" + a.id + "&token=" + srv.token,
        headers: { Host: "127.0.0.1:" + srv.port } }, (res) => { res.once("data", () => { req.destroy(); resolve(); }); });
    });
    await new Promise((r) => setTimeout(r, 300));
    const c = (await request(srv, "/api/cancel", { body: { id: a.id } })).json;
    assert.strictEqual(c.state, "cancelled");
    const bj = await finish(srv, b.id);
    assert.strictEqual(bj.state, "done");
    await new Promise((r) => setTimeout(r, 300));
    assert.deepStrictEqual(children(srv.proc.pid).filter((l) => /Z/.test(l.split(/\s+/)[1])), [], "no zombie workers");
    assert.strictEqual((await request(srv, "/api/cancel", { body: { id: "nope" } })).status, 404);
  });

  await t.test("modes and a bearing", async () => {
    const m = (await request(srv, "/api/jobs", { body: { kind: "modes", target: "htype_reference" } })).json;
    assert.strictEqual((await finish(srv, m.id)).state, "done");
    const res = (await request(srv, "/api/result?id=" + m.id)).json;
    const cli = execFileSync(NANOSTAGE, ["modes", "htype_reference", "-o", path.join(srv.tmp, "modes")]).toString();
    assert.ok(cli.includes(res.table), "the mode table of `nanostage modes`");
    assert.ok(res.frf.length >= 3);
    const b = await request(srv, "/api/bearing?name=orifice_40mm_5bar");
    assert.strictEqual(b.status, 200);
    assert.ok(b.json.gap.length > 10 && b.json.gap.length === b.json.load.length);
    assert.strictEqual((await request(srv, "/api/bearing?name=../x")).status, 400);
  });

  await t.test("Ctrl-C stops the server and its workers", async () => {
    const r = (await request(srv, "/api/jobs", { body: { kind: "study", target: "S1", quick: true } })).json;
    assert.strictEqual(r.state, "running");
    const kids = children(srv.proc.pid).map((l) => Number(l.split(/\s+/)[0]));
    assert.ok(kids.length >= 1);
    const end = await srv.stop();
    assert.strictEqual(end.code, 0);
    assert.match(end.out(), /nanostage gui: stopped/);
    for (const k of kids) assert.throws(() => process.kill(k, 0), "worker " + k + " ended");
  });
});
