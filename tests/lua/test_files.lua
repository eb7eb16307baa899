-- Result files under attack and interruption (docs/RESULTS.md): temporaries
-- and locks never follow a planted symlink; temporaries get unique names out
-- of '*.png' globs, mode 0600 until they get the final mode; a result set is
-- the old one or the new one, with a manifest readers check; leftover
-- temporaries of dead writers are removed; a Ctrl-C stops a large write.
local ns = require "nanostage"
local check = require "check"
local q, sh, read = check.q, check.sh, check.read
local results = require "nanostage.results"
local core = ns.core

local tmp = check.tmpdir "files"
local pid = core.proc_getpid()

local function mode(path) return (sh("stat -c %a " .. q(path)):match "%d+") end
local function is_link(path) return sh("test -L " .. q(path) .. " && echo link"):find "link" ~= nil end
local umask = tonumber(sh("umask"):match "%d+", 8)
local final_mode = ("%o"):format(tonumber("666", 8) & ~umask)

-- 5: the predictable names of earlier versions, planted as symlinks to a victim
local victim = check.write(tmp .. "/victim", "precious\n")
local d5 = tmp .. "/plant"
assert(core.fs_mkdir_p(d5))
local plants = { d5 .. "/f.txt.tmp." .. pid, d5 .. "/fig.png.tmp." .. pid .. ".png", d5 .. "/timeseries.csv.tmp." .. pid,
                 d5 .. "/summary.json.tmp." .. pid, d5 .. "/manifest.json.tmp." .. pid }
for _, p in ipairs(plants) do sh(("ln -s %s %s"):format(q(victim), q(p))) end
check.ok(core.fs_write_atomic(d5 .. "/f.txt", "new\n"), "atomic write beside planted symlinks")
local ok, err = core.plot { file = d5 .. "/fig.png", width = 200, height = 150,
                            panels = { { lines = { { x = { 0, 1 }, y = { 0, 1 } } } } } }
check.ok(ok, "figure beside planted symlinks: " .. tostring(err))
local puck = { bodies = { { name = "puck", mass = 1, inertia = { 1e-3, 1e-3, 1e-3 }, r0 = { 0, 0, 1e-5 } } },
               trajectory = { segments = { { kind = "dwell", duration = 0.05 } } } }
local run = require("nanostage.run").from_model(core.model(puck), "puck")
run:write(d5)
check.eq(read(victim), "precious\n", "the victim behind the planted symlinks is untouched")
check.eq(read(d5 .. "/f.txt"), "new\n", "the atomic write landed")
for _, p in ipairs(plants) do check.ok(is_link(p), "a planted symlink is left alone: " .. p) end

-- 5: the temporary: unique, hidden, '.tmp' suffix, O_EXCL, mode 0600, then the final mode
local dt = tmp .. "/temps"
assert(core.fs_mkdir_p(dt))
local t1, t2 = assert(core.fs_temp(dt .. "/fig8.png")), assert(core.fs_temp(dt .. "/fig8.png"))
local n1 = t1:name():match "[^/]+$"
check.ok(n1:match("^%.fig8%.png%." .. pid .. "%.[%w]+%.tmp$"), "temporary name: " .. n1)
check.ok(t1:name() ~= t2:name(), "two temporaries of one target have different names")
check.eq(mode(t1:name()), "600", "a temporary is created with mode 0600")
check.eq(sh("cd " .. q(dt) .. " && ls *.png"), "ls: cannot access '*.png': No such file or directory\n",
  "no temporary matches *.png")
check.ok(t1:write "abc", "temp:write")
local okc, size, sha = t1:commit()
check.ok(okc and size == 3 and sha == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
  "commit: size and SHA-256 of 'abc': " .. tostring(sha))
check.eq(mode(dt .. "/fig8.png"), final_mode, "the committed file has mode 0666 less the umask")
local t2name = t2:name()
t2:discard()
check.ok(not core.fs_exists(t2name), "a discarded temporary is removed")
do
  local t3name = assert(core.fs_temp(dt .. "/gone.txt")):name()
  collectgarbage() collectgarbage()
  check.ok(not core.fs_exists(t3name), "a temporary collected uncommitted is removed")
end

-- 5: the lock file is never opened through a symlink
sh(("ln -s %s %s"):format(q(victim), q(d5 .. "/.lock")))
check.rejects({ "cannot open the lock file '" .. d5 .. "/.lock': it is a symbolic link" }, core.proc_lock, d5 .. "/.lock")
check.eq(read(victim), "precious\n", "the victim behind the planted lock symlink is untouched")

-- 6: a result set: manifest last, naming the run and every file's size and SHA-256
local d6 = tmp .. "/set"
run:write(d6)
local m = assert(results.verify(d6, run:summary().model_hash))
check.eq(m.format, "nanostage-results/1", "manifest format")
check.eq(m.stage, "puck", "manifest stage")
for _, name in ipairs { "timeseries.csv", "summary.json" } do
  local _, sz, h = core.fs_digest(d6 .. "/" .. name)
  check.ok(m.files[name].size == sz and m.files[name].sha256 == h, "manifest entry of " .. name)
end
check.rejects({ "the set is of run" }, results.verify, d6, "0123456789abcdef")
-- a mixed set (the summary of another run beside this CSV) and a changed file are refused
local longer = require("nanostage.run").from_model(core.model {
  bodies = puck.bodies, trajectory = { segments = { { kind = "dwell", duration = 0.08 } } } }, "puck")
local other = tmp .. "/other"
longer:write(other)
assert(core.fs_rename(other .. "/summary.json", d6 .. "/summary.json"))
check.rejects({ d6 .. "/summary.json: ", "the set is mixed or changed" }, results.verify, d6)
run:write(d6)
check.ok(results.verify(d6), "rewritten set verifies")
local f = assert(io.open(d6 .. "/timeseries.csv", "ab"))
f:write "0,0\n"
f:close()
check.rejects({ d6 .. "/timeseries.csv: ", "the manifest says" }, results.verify, d6)
assert(core.fs_remove(d6 .. "/manifest.json"))
check.rejects({ "no manifest" }, results.verify, d6)
-- a failed rewrite leaves the old set whole; no temporary remains
run:write(d6)
local before = read(d6 .. "/manifest.json")
check.raises({ "results.write: file 2" }, results.write, d6, { { "a.txt", "x" }, { "../b.txt", "y" } })
check.raises({ "boom" }, results.write, d6, { { "timeseries.csv", function() return nil, "boom" end } })
check.eq(read(d6 .. "/manifest.json"), before, "the old manifest stays after failed rewrites")
check.ok(results.verify(d6), "the old set still verifies")
for _, n in ipairs(core.fs_list(d6)) do check.ok(not n:find "%.tmp$", "temporary left after a failure: " .. n) end

-- 7: leftover temporaries of dead writers (this and earlier versions' names) are removed on resume
local d7 = tmp .. "/leftover"
assert(core.fs_mkdir_p(d7))
local dead = tonumber(sh("sh -c 'echo $$'"):match "%d+") -- a process that has ended
local left = { ".fig8.png." .. dead .. ".Ab12Cd.tmp", "fig8_dx_fy_closed.png.tmp." .. dead .. ".png",
               "timeseries.csv.tmp." .. dead }
local keep = { ".fig8.png." .. pid .. ".Ab12Cd.tmp", "notes.tmp." .. dead .. ".txt", "fig8.png" }
for _, n in ipairs(left) do check.write(d7 .. "/" .. n, "partial") end
for _, n in ipairs(keep) do check.write(d7 .. "/" .. n, "keep") end
run:write(d7) -- a result set written here again removes them
for _, n in ipairs(left) do check.ok(not core.fs_exists(d7 .. "/" .. n), "leftover temporary removed: " .. n) end
for _, n in ipairs(keep) do check.ok(core.fs_exists(d7 .. "/" .. n), "kept (a live writer's, or not a temporary): " .. n) end
check.eq(core.fs_clean_temps(d7), 0, "nothing more to clean")
local fig = d7 .. "/fig8_dx_fy_closed.png.tmp." .. dead .. ".png"
check.write(fig, "partial")
require("nanostage.study").options = { output = d7 }
require("nanostage.study").context "S99" -- a study resumed in its report directory
require("nanostage.study").options = nil
check.ok(not core.fs_exists(fig), "a study's leftover figure temporary is removed when it runs again")

-- 6, 7: SIGKILL while two runs are written over each other: the set on disk
-- always verifies or has no manifest, and the next write removes the leftovers
local exe = os.getenv "NANOSTAGE_EXE"
if exe then
  local swap = check.write(tmp .. "/swap.lua", ([[
local ns = require "nanostage"
local function run(T)
  return require("nanostage.run").from_model(ns.core.model { bodies = %s, trajectory = { segments = {
    { kind = "dwell", duration = T } } } }, "puck")
end
local a, b = run(0.2), run(0.3)
io.stdout:write("ready\n") io.stdout:flush()
while true do a:write(arg[1]) b:write(arg[1]) end
]]):format("{ { name = 'puck', mass = 1, inertia = { 1e-3, 1e-3, 1e-3 }, r0 = { 0, 0, 1e-5 } } }"))
  local verified, unmarked = 0, 0
  for k, delay in ipairs { 0.05, 0.13, 0.21, 0.37 } do
    local dir = ("%s/swap%d"):format(tmp, k)
    local out = sh(("%s run %s %s > %s/log & p=$!; i=0; while ! grep -q ready %s/log 2>/dev/null && [ $i -lt 600 ]; "
                    .. "do sleep 0.05; i=$((i+1)); done; sleep %g; kill -KILL $p; wait $p")
                   :format(q(exe), q(swap), q(dir), q(tmp), q(tmp), delay))
    check.ok(not out:find "Segmentation", "swap: " .. out)
    local mm = results.verify(dir)
    if mm then
      verified = verified + 1
      local s = ns.json.decode(read(dir .. "/summary.json"))
      check.eq(s.model_hash, mm.run, "the summary is of the run the manifest names")
    else
      unmarked = unmarked + 1
      check.ok(not core.fs_exists(dir .. "/manifest.json") or not results.verify(dir), "an unverified set")
    end
    run:write(dir)
    for _, n in ipairs(core.fs_list(dir)) do check.ok(not n:find "%.tmp$", "leftover after resume: " .. n) end
  end
  print(("test_files: SIGKILL mid-rewrite: %d sets verified, %d without a valid manifest"):format(verified, unmarked))

  -- 6: Ctrl-C during a large write stops it inside the write, leaving the old set whole (the signal is
  -- sent once the write's temporary file exists: 900 001 rows, ≈ 0.5 s of writing, not a fixed delay)
  local big = check.write(tmp .. "/big.lua", [[
local ns = require "nanostage"
local r = require("nanostage.run").from_model(ns.core.model { bodies = { { name = "puck", mass = 1,
  inertia = { 1e-3, 1e-3, 1e-3 }, r0 = { 0, 0, 1e-5 } } }, trajectory = { segments = {
  { kind = "dwell", duration = 90 } } } }, "puck")
local cols = r.core:columns()
io.stdout:write("ready\n") io.stdout:flush()
require("nanostage.results").write(arg[1], { { "timeseries.csv", function(t) return r.core:write_csv(t, cols) end } })
io.stdout:write("finished\n")
]])
  local dir = tmp .. "/bigset"
  run:write(dir)
  local t0 = core.proc_clock()
  local out, code = sh(("NANOSTAGE_NO_TRACEBACK=1 %s run %s %s > %s/biglog 2>&1 & p=$!; i=0; "
                        .. "while ! grep -q ready %s/biglog 2>/dev/null && [ $i -lt 600 ]; do sleep 0.02; i=$((i+1)); done; "
                        .. "i=0; while ! ls -a %s | grep -q '[.]tmp$' && [ $i -lt 3000 ]; do sleep 0.005; i=$((i+1)); done; "
                        .. "kill -INT $p; wait $p; s=$?; cat %s/biglog; exit $s")
                       :format(q(exe), q(big), q(dir), q(tmp), q(tmp), q(dir), q(tmp)))
  print(("test_files: Ctrl-C during a 900001-row CSV write: exit %s after %.2f s (including the simulation)")
        :format(tostring(code), core.proc_clock() - t0))
  check.ok(code == 130, "Ctrl-C during a write: status 130, got " .. tostring(code) .. "\n" .. out)
  check.contains(out, { "writing '" .. dir .. "/timeseries.csv': interrupted" }, "stopped inside the write")
  check.ok(not out:find("finished", 1, true), "the write did not finish")
  check.ok(results.verify(dir, run:summary().model_hash), "the old set stays whole after an interrupted write")
  for _, n in ipairs(core.fs_list(dir)) do check.ok(not n:find "%.tmp$", "temporary left after Ctrl-C: " .. n) end
end

check.done "test_files"
