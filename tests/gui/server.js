// Starts `nanostage gui --port 0` with fresh library and run directories for
// a test; resolves to {url, base, token, port, proc, userdir, stop()}.
"use strict";
const { spawn } = require("node:child_process");
const fs = require("node:fs");
const path = require("node:path");
const os = require("node:os");

function start(nanostage, extra = []) {
  const tmp = fs.mkdtempSync(path.join(process.env.NS_TEST_TMP || os.tmpdir(), "gui-"));
  const userdir = path.join(tmp, "library"), rundir = path.join(tmp, "runs");
  const proc = spawn(nanostage, ["gui", "--port", "0", "--library", userdir, "--runs", rundir, ...extra],
    { stdio: ["ignore", "pipe", "pipe"] });
  let out = "", err = "";
  proc.stderr.on("data", (d) => { err += d; });
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error("the server printed no URL in 20 s: " + out + err)), 20000);
    proc.on("exit", (code) => reject(new Error(`the server exited (${code}): ${out}${err}`)));
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/(http:\/\/127\.0\.0\.1:(\d+))\/\?token=([0-9a-f]{32})/);
      if (!m) return;
      clearTimeout(timer);
      const stopped = new Promise((res) => proc.on("exit", (code, sig) => res({ code, sig, out: () => out, err: () => err })));
      resolve({ url: m[0], base: m[1], port: Number(m[2]), token: m[3], proc, tmp, userdir, rundir,
        output: () => out, stop: () => { proc.kill("SIGINT"); return stopped; }, stopped });
    });
  });
}
module.exports = { start };
