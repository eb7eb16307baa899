-- Sweeps that stop (docs/RESULTS.md, "Sweeps"): workers die with their
-- parent and never hold its lock, the next sweep takes the dead parent's lock
-- over with a message; Ctrl-C and --timeout stop a sweep whose worker is stuck
-- in a user callback, killing the worker; coroutine.yield inside a callback is
-- an error; a worker's disk error (EFBIG, ENOSPC) reaches the user with its
-- message. The bounds on waiting below are generous (a loaded machine); the
-- measured times are printed.
local ns = require "nanostage"
local check = require "check"
local q, sh, read = check.q, check.sh, check.read
local sweep = require "nanostage.sweep"
local core = ns.core

local exe = os.getenv "NANOSTAGE_EXE"
local tmp = check.tmpdir "sweep_stop"
local stage = ns.stage "htype_reference"

-- whether process pid runs (a zombie, ended but not yet reaped by init, does not)
local function alive(pid)
  local stat = read("/proc/" .. pid .. "/stat")
  return stat ~= nil and stat:match "^%d+ %b() (%a)" ~= "Z"
end
-- waits up to limit seconds for pred(); returns whether it held and the time waited
local function wait_for(pred, limit)
  local t0 = core.proc_clock()
  while not pred() do
    if core.proc_clock() - t0 > limit then return false, limit end
    sh "sleep 0.05"
  end
  return true, core.proc_clock() - t0
end

-- coroutine.yield inside a callback: an error, in a worker and in this process
for _, workers in ipairs { 1, 0 } do
  local co = coroutine.wrap(function()
    return sweep.one(stage, "drive.y.dx", { "0 mm" }, { dir = tmp .. "/yield" .. workers, workers = workers,
      progress = false, prepare = function() coroutine.yield "suspended" end })
  end)
  check.raises({ "drive.y.dx = 0 mm: sweep: the prepare callback called coroutine.yield; a sweep case cannot be suspended" }, co)
end
check.raises({ "the extract callback called coroutine.yield" }, coroutine.wrap(function()
  return sweep.one(stage, "drive.y.dx", { "0 mm" }, { dir = tmp .. "/yield_x", workers = 1, progress = false,
    extract = function() coroutine.yield() end })
end))

if not exe then
  print "test_sweep_stop: NANOSTAGE_EXE not set, the child-process cases skipped"
  check.done "test_sweep_stop"
  return
end

-- a sweep whose worker writes its pid, then hangs in the prepare callback (a
-- pcall that swallows its own interruption, so only a kill stops it)
local stuck = check.write(tmp .. "/stuck.lua", [[
local ns = require "nanostage"
local sweep = require "nanostage.sweep"
local dir, pidfile = arg[1], arg[2]
sweep.one(ns.stage "htype_reference", "drive.y.dx", { "0 mm" }, { dir = dir, workers = 1, progress = false,
  prepare = function()
    local f = assert(io.open(pidfile, "w")) f:write(ns.core.proc_getpid()) f:close()
    while true do pcall(function() while true do end end) end
  end })
]])
local function start_stuck(tag, host_opts)
  local dir, pidfile, log = tmp .. "/" .. tag, tmp .. "/" .. tag .. ".worker", tmp .. "/" .. tag .. ".log"
  local out = sh(("NANOSTAGE_NO_TRACEBACK=1 %s %s run %s %s %s > %s 2>&1 & echo $!")
                 :format(q(exe), host_opts or "", q(stuck), q(dir), q(pidfile), q(log)))
  local parent = tonumber(out:match "%d+")
  local ok = wait_for(function() return read(pidfile) ~= nil and read(pidfile) ~= "" end, 60)
  check.ok(ok, tag .. ": the worker started")
  return dir, parent, tonumber(read(pidfile)), log
end
-- waits for the parent to end (its messages are in its log), then for its
-- worker; kills what is left; returns whether each ended and the time waited
local function stopped(tag, parent, worker, limit)
  local gone, waited = wait_for(function() return not alive(parent) end, limit)
  local wgone = wait_for(function() return not alive(worker) end, 10)
  if not gone then sh("kill -KILL " .. parent) end
  if not wgone then sh("kill -KILL " .. worker) end
  return gone, wgone, waited
end

-- SIGKILL of the parent: the worker dies with it; the next sweep takes the lock over
do
  local dir, parent, worker = start_stuck "killed"
  sh("kill -KILL " .. parent)
  local wgone, waited = wait_for(function() return not alive(worker) end, 10)
  if not wgone then sh("kill -KILL " .. worker) end
  print(("test_sweep_stop: SIGKILL of the parent: its worker ended after %.2f s"):format(waited))
  check.ok(wgone, "the worker dies with its parent")
  local resume = check.write(tmp .. "/resume.lua", ([[
local ns = require "nanostage"
local r = require("nanostage.sweep").one(ns.stage "htype_reference", "drive.y.dx", { "0 mm" },
  { dir = %q, workers = 1, progress = false, stop_after = 0 })
print("resumed", r.interrupted)
]]):format(dir))
  local out, code = sh(("%s run %s"):format(q(exe), q(resume)))
  check.ok(code == 0, "resume after the parent's SIGKILL: " .. out)
  check.contains(out, { ("nanostage: sweep directory '%s': taking over its lock from process %d, which ended without releasing it")
                        :format(dir, parent), "resumed\ttrue" }, "stale lock taken over")
end

-- Ctrl-C (to the parent only) and --timeout: the sweep stops and kills its stuck worker
do
  local _, parent, worker, log = start_stuck "sigint"
  sh("kill -INT " .. parent)
  local gone, wgone, waited = stopped("sigint", parent, worker, 10)
  print(("test_sweep_stop: Ctrl-C of a sweep with a stuck worker: stopped after %.2f s"):format(waited))
  check.ok(gone, "Ctrl-C stops the sweep")
  check.ok(wgone, "Ctrl-C kills the stuck worker")
  check.contains(read(log), { "sweep.lua:", ": interrupted" }, "Ctrl-C message")
end
do -- the limit leaves the worker time to start on a loaded machine (or under ASan)
  local t0 = core.proc_clock()
  local _, parent, worker, log = start_stuck("timeout", "--timeout 8")
  local gone, wgone = stopped("timeout", parent, worker, 40)
  print(("test_sweep_stop: --timeout 8 with a stuck worker: stopped %.2f s after the start"):format(core.proc_clock() - t0))
  check.ok(gone and wgone, "--timeout stops the sweep and kills the stuck worker")
  local text = read(log)
  check.contains(text, { "sweep.lua:", "time limit of 8.0 s exceeded" }, "timeout message")
  check.ok(not text:find("did not stop", 1, true), "stopped by the sweep, not by the host's last resort:\n" .. text)
end

-- disk errors in a worker reach the user with their message (the series
-- file, written first and larger than 100 blocks, hits the limit)
local big = check.write(tmp .. "/big.lua", [[
local ns = require "nanostage"
require("nanostage.sweep").one(ns.stage "htype_reference", "drive.y.dx", { "0 mm" },
  { dir = arg[1], workers = 1, progress = false, series = true })
]])
do
  local dir = tmp .. "/efbig"
  local out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 sh -c 'ulimit -f 100; exec %s run %s %s'"):format(q(exe), q(big), q(dir)))
  check.ok(code == 1, "EFBIG in a worker: status 1\n" .. out)
  check.contains(out, { "1 of 1 cases failed", "drive.y.dx = 0 mm: cannot write '" .. dir .. "/cases/", ".h5': File too large" },
    "EFBIG message")
  check.ok(not out:find("worker exited with status", 1, true), "not a bare exit status")
end
do -- ENOSPC: a 64 KiB tmpfs in a private mount namespace (root only; skipped elsewhere)
  local dir = tmp .. "/enospc"
  assert(core.fs_mkdir_p(dir))
  local out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 unshare -m sh -c 'mount -t tmpfs -o size=64k tmpfs %s || exit 77; exec %s run %s %s'")
                       :format(q(dir), q(exe), q(big), q(dir)))
  if code == 77 or out:find("unshare: ", 1, true) then
    print "test_sweep_stop: ENOSPC case skipped (no private tmpfs mount here)"
  else
    check.ok(code == 1, "ENOSPC in a worker: status 1\n" .. out)
    check.contains(out, { "drive.y.dx = 0 mm: cannot write '" .. dir .. "/cases/", ".h5': No space left on device" },
      "ENOSPC message")
  end
end

check.done "test_sweep_stop"
