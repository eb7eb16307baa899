-- The nanostage host under stress, each case in a child process: runaway
-- scripts (--timeout), memory exhaustion (--max-memory), Ctrl-C during Lua
-- code and during a run, SIGKILL during a run and during writes, bytecode,
-- disk full (/dev/full, ulimit -f). Each asserts the message, the exit status
-- and that no partial result file is left (docs/RELIABILITY.md).
local ns = require "nanostage"
local check = require "check"
local q, sh, read = check.q, check.sh, check.read
local core = ns.core

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_host: NANOSTAGE_EXE not set, skipped"
  return
end
local tmp = check.tmpdir "host"
local abs_fixtures = arg[0]:match "^(.*)/[^/]*$" .. "/fixtures/reliability"


-- runs a shell command; returns its output (stdout and stderr) and exit status

local function script(name, text) return check.write(tmp .. "/" .. name, text) end

local function has(out, subs, what)
  for _, s in ipairs(subs) do
    check.ok(out:find(s, 1, true), ("%s: output lacks %q:\n%s"):format(what, s, out))
  end
  check.ok(not out:find("Segmentation", 1, true) and not out:find("Aborted", 1, true)
           and not out:find("core dumped", 1, true) and not out:find("PANIC", 1, true), what .. ": crashed:\n" .. out)
end

local function lines(s)
  local n = 0
  for _ in s:gmatch "[^\n]+" do n = n + 1 end
  return n
end

-- no file in dir (recursively, one level) whose name looks like a result,
-- unless it is complete
local function listing(dir)
  local out = {}
  for _, n in ipairs(core.fs_list(dir) or {}) do out[#out + 1] = n end
  return out
end


-- a timeseries.csv is complete when every line has the header's column count
-- and the file ends with a newline
local function csv_complete(path, min_rows)
  local s = read(path)
  if not s or s:sub(-1) ~= "\n" then return false end
  local ncol, rows = nil, 0
  for line in s:gmatch "([^\n]*)\n" do
    local _, commas = line:gsub(",", ",")
    if not ncol then ncol = commas elseif commas ~= ncol then return false end
    rows = rows + 1
  end
  return rows - 1 >= (min_rows or 1)
end

local function json_complete(path)
  local s = read(path)
  return s ~= nil and ns.json.decode(s) ~= nil and s:find("model_hash", 1, true) ~= nil
end

local function no_partial(dir, what)
  for _, n in ipairs(listing(dir)) do
    check.ok(not n:find("%.tmp%.") and not n:find("%.tmp$"), what .. ": temporary file left: " .. n)
    if n == "timeseries.csv" then check.ok(csv_complete(dir .. "/" .. n), what .. ": incomplete " .. n) end
    if n == "summary.json" then check.ok(json_complete(dir .. "/" .. n), what .. ": incomplete " .. n) end
  end
end

local cases = 0
local function case() cases = cases + 1 end

-- runaway scripts ------------------------------------------------------------
local loop = script("loop.lua", "local n = 0\nwhile true do n = n + 1 end\n")
local t0 = core.proc_clock and core.proc_clock() or os.time()
local out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 %s --timeout 0.5 run %s"):format(q(exe), q(loop)))
local dt = (core.proc_clock and core.proc_clock() or os.time()) - t0
case()
has(out, { "loop.lua:2:", "time limit of 0.5 s exceeded" }, "infinite loop, --timeout")
check.ok(code == 1 and lines(out) == 1 and dt < 5, ("infinite loop: status %s, %d lines, %.2f s"):format(code, lines(out), dt))
case()
out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 NANOSTAGE_TIMEOUT=0.3 %s run %s"):format(q(exe), q(loop)))
has(out, { "time limit of 0.3 s exceeded" }, "infinite loop, NANOSTAGE_TIMEOUT")
check.ok(code == 1, "NANOSTAGE_TIMEOUT: status 1")
case() -- a runaway inside a coroutine and a pcall that swallows errors: still stopped
local swallow = script("swallow.lua", [[
local co = coroutine.wrap(function() while true do pcall(function() while true do end end) end end)
co()
]])
out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 %s --timeout 0.5 run %s"):format(q(exe), q(swallow)))
has(out, { "time limit exceeded and the script did not stop; ended" }, "runaway under pcall")
check.ok(code == 1, "runaway under pcall and in a coroutine: status 1")
case()
out, code = sh(("%s --timeout abc run %s"):format(q(exe), q(loop)))
has(out, { "--timeout: invalid number of seconds 'abc'" }, "bad --timeout")
check.ok(code == 2, "bad --timeout: status 2")
case()
out, code = sh(("%s --max-memory lots run %s"):format(q(exe), q(loop)))
has(out, { "--max-memory: invalid size 'lots'" }, "bad --max-memory")
check.ok(code == 2, "bad --max-memory: status 2")

-- memory exhaustion -------------------------------------------------------------
local hog = script("hog.lua", "local t = {}\nfor i = 1, math.huge do t[i] = { i, tostring(i) } end\n")
for _, form in ipairs { "--max-memory 64M run %s", "--max-memory 64MiB run %s" } do
  case()
  out, code = sh(("%s " .. form):format(q(exe), q(hog)))
  has(out, { "nanostage: not enough memory", "the Lua heap reached its cap of 64 MiB" }, "memory exhaustion")
  check.ok(code == 1 and lines(out) == 2, ("memory exhaustion: status %s, output:\n%s"):format(code, out))
end
case()
local strhog = script("strhog.lua", "local s = 'x'\nwhile true do s = s .. s end\n")
out, code = sh(("NANOSTAGE_MAX_MEMORY=32M %s run %s"):format(q(exe), q(strhog)))
has(out, { "not enough memory", "cap of 32 MiB" }, "string doubling")
check.ok(code == 1, "string doubling: status 1")
case() -- the cap is an error the script can catch; the host goes on
local catch = script("catch.lua", [[
local ok, err = pcall(function() local t = {} for i = 1, math.huge do t[i] = {} end end)
collectgarbage()
print("caught", ok, err)
]])
out, code = sh(("%s --max-memory 48M run %s"):format(q(exe), q(catch)))
has(out, { "caught\tfalse\tnot enough memory" }, "caught memory error")
check.ok(code == 0, "caught memory error: status 0")

-- Ctrl-C -------------------------------------------------------------------------
case() -- in Lua code
-- the interrupt is sent once the script runs (a marker file), not after a fixed sleep that a loaded machine outruns
local marker = tmp .. "/loop_started"
local loopm = script("loopm.lua", ("io.open(%q, 'w'):close()\nlocal n = 0\nwhile true do n = n + 1 end\n"):format(marker))
out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 %s run %s & p=$!; for i in $(seq 600); do [ -e %s ] && break; sleep 0.05; done; "
                .. "kill -INT $p; wait $p"):format(q(exe), q(loopm), q(marker)))
has(out, { "loopm.lua:3: interrupted" }, "Ctrl-C in a loop")
check.ok(code == 130, "Ctrl-C: status 130, got " .. tostring(code))

-- a script that writes a short run, then a long one; each to its directory
local two = script("two_runs.lua", ([[
local ns = require "nanostage"
ns.add_path(%q)
local out = arg[1]
ns.stage("htype_reference"):simulate{}:write(out .. "/r1")
io.stdout:write("r1 written\n") io.stdout:flush()
ns.stage("tfx_long"):simulate{}:write(out .. "/r2")
io.stdout:write("r2 written\n")
]]):format(abs_fixtures .. "/long"))
case()
do
  local dir = tmp .. "/sigint"
  out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 %s run %s %s & p=$!; "
                  .. "i=0; while [ ! -f %s/r1/summary.json ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
                  .. "sleep 0.3; kill -INT $p; wait $p"):format(q(exe), q(two), q(dir), q(dir)))
  has(out, { "r1 written", "stage 'tfx_long': run cancelled at t = " }, "Ctrl-C during a run")
  check.ok(not out:find("r2 written", 1, true) and code == 130, ("Ctrl-C during a run: status %s\n%s"):format(code, out))
  check.ok(csv_complete(dir .. "/r1/timeseries.csv", 1000) and json_complete(dir .. "/r1/summary.json"),
    "the finished run's files stay intact")
  check.ok(#listing(dir .. "/r2") == 0, "nothing of the cancelled run: " .. table.concat(listing(dir .. "/r2"), " "))
  no_partial(dir .. "/r1", "Ctrl-C")
end
case() -- `nanostage simulate` interrupted: exit 130, no result files
do
  local dir = tmp .. "/sigint_sim"
  -- the signal must land inside the run: on a slow (sanitizer, loaded)
  -- machine 0.8 s may still be the library scan, which is "Ctrl-C during Lua
  -- code" above, so wait longer until it does (tfx_long integrates for ~10 s)
  for _, wait in ipairs { 0.8, 2, 5 } do
    out, code = sh(("NANOSTAGE_PATH=%s %s simulate tfx_long -o %s & p=$!; sleep %s; kill -INT $p; wait $p")
                   :format(q(abs_fixtures .. "/long"), q(exe), q(dir), wait))
    if not (code == 130 and out:find("interrupted", 1, true)) then break end
  end
  has(out, { "nanostage: stage 'tfx_long': run cancelled at t = " }, "Ctrl-C during simulate")
  check.ok(code == 130 and lines(out) == 1, ("simulate interrupted: status %s\n%s"):format(code, out))
  check.ok(not core.fs_exists(dir .. "/timeseries.csv") and not core.fs_exists(dir .. "/summary.json"),
    "no result files after an interrupted simulate")
end

-- SIGKILL: during a run, and during repeated writes of one directory ----------------
case()
do
  local dir = tmp .. "/sigkill"
  out, code = sh(("%s run %s %s & p=$!; "
                  .. "i=0; while [ ! -f %s/r1/summary.json ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
                  .. "sleep 0.3; kill -KILL $p; wait $p"):format(q(exe), q(two), q(dir), q(dir)))
  check.ok(code == 137, "SIGKILL: status 137, got " .. tostring(code))
  check.ok(csv_complete(dir .. "/r1/timeseries.csv", 1000) and json_complete(dir .. "/r1/summary.json"), "r1 intact after SIGKILL")
  check.ok(not core.fs_exists(dir .. "/r2/timeseries.csv") and not core.fs_exists(dir .. "/r2/summary.json"),
    "no result file of the killed run")
end
local rewrite = script("rewrite.lua", [[
local ns = require "nanostage"
local r = ns.stage("htype_reference"):simulate{}
io.stdout:write("ready\n") io.stdout:flush()
for i = 1, 1000 do r:write(arg[1]) end
]])
for k, delay in ipairs { 0.6, 0.75, 0.9, 1.05, 1.2 } do
  case()
  local dir = ("%s/rewrite%d"):format(tmp, k)
  sh(("%s run %s %s & p=$!; sleep %g; kill -KILL $p; wait $p"):format(q(exe), q(rewrite), q(dir), delay))
  -- after a kill mid-write: the files there are whole; a temporary may remain
  for _, n in ipairs(listing(dir)) do
    if n == "timeseries.csv" then check.ok(csv_complete(dir .. "/" .. n, 1000), "SIGKILL mid-write: torn " .. n) end
    if n == "summary.json" then check.ok(json_complete(dir .. "/" .. n), "SIGKILL mid-write: torn " .. n) end
    check.ok(n == "timeseries.csv" or n == "summary.json" or n == "manifest.json" or n:find "^%..*%.tmp$",
      "unexpected file " .. n)
  end
end

-- bytecode ---------------------------------------------------------------------
case()
local bc = check.write(tmp .. "/compiled.lua", string.dump(function() print "bytecode ran" end))
out, code = sh(("%s run %s"):format(q(exe), q(bc)))
has(out, { "attempt to load a binary chunk (mode is 't')" }, "bytecode script")
check.ok(code == 1 and not out:find("bytecode ran", 1, true), "bytecode script refused")

-- disk full and file-size limits ------------------------------------------------
case()
out, code = sh(("%s simulate htype_reference -o /dev/full/x"):format(q(exe)))
has(out, { "nanostage: cannot create directory '/dev/full': Not a directory" }, "-o /dev/full/x")
check.ok(code == 1, "-o /dev/full/x: status 1")
case()
out, code = sh(("%s dump htype_reference -o /dev/full"):format(q(exe)))
has(out, { "cannot write '/dev/full': not a regular file" }, "dump -o /dev/full")
check.ok(code == 1 and sh("test -c /dev/full && echo device"):find "device", "/dev/full is still a device")
case()
out, code = sh("cat /etc/hostname > /dev/full")
check.ok(code ~= 0, "the shell sees ENOSPC on /dev/full (sanity)")
local w = script("write_full.lua", [[
local ns = require "nanostage"
local f = assert(io.open("/dev/full", "w"))
local ok, err = f:write(("x"):rep(1 << 16))
local okf, errf = f:flush()
print("write to /dev/full:", ok and "ok" or err, okf and "flushed" or errf)
f:close()
print("alive")
]])
case()
out, code = sh(("%s run %s"):format(q(exe), q(w)))
has(out, { "No space left on device", "alive" }, "io.write to /dev/full")
for _, limit in ipairs { 100, 2000 } do -- KiB: below the CSV, then below the CSV but above the JSON
  case()
  local dir = ("%s/ulimit%d"):format(tmp, limit)
  out, code = sh(("ulimit -f %d; %s simulate htype_reference -o %s"):format(limit, q(exe), q(dir)))
  has(out, { "nanostage: cannot write '" .. dir .. "/timeseries.csv': File too large" }, "ulimit -f " .. limit)
  check.ok(code == 1, "ulimit: status 1")
  check.ok(#listing(dir) == 0, "ulimit: nothing left in the directory: " .. table.concat(listing(dir), " "))
end
case() -- an earlier complete result stays when the rewrite fails
do
  local dir = tmp .. "/keep"
  out, code = sh(("%s simulate htype_reference -o %s"):format(q(exe), q(dir)))
  check.ok(code == 0, "first write: " .. out)
  local before = read(dir .. "/summary.json")
  out, code = sh(("ulimit -f 100; %s simulate htype_reference -o %s"):format(q(exe), q(dir)))
  check.ok(code == 1 and out:find("File too large", 1, true), "rewrite under ulimit fails: " .. out)
  check.ok(read(dir .. "/summary.json") == before and csv_complete(dir .. "/timeseries.csv", 1000),
    "the earlier result is intact")
  no_partial(dir, "ulimit rewrite")
end

-- help names the host options
case()
out, code = sh(("%s --help"):format(q(exe)))
has(out, { "--max-memory SIZE", "--timeout SECONDS", "usage: nanostage [HOST OPTIONS] COMMAND", "--traceback" }, "--help")

check.bad = check.bad + cases
print(("test_host: %d child-process cases"):format(cases))
check.done "test_host"
