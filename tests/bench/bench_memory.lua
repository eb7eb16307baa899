-- Benchmark: peak memory (the largest resident set of a whole process,
-- ru_maxrss as GNU time's %M reports it) of the default run, of a streamed
-- run, and of a 60 s run at 10 kHz (600 001 samples) streamed and in memory;
-- with the floor: the host and its libraries, and the stage loaded and
-- compiled. Each measurement is a fresh process, so the numbers do not depend
-- on the machine's load. Prints a Markdown table (docs/PERFORMANCE.md,
-- target 6 of issue 14).
--   build/nanostage run tests/bench/bench_memory.lua [--no-memory-60s]
local ns = require "nanostage"
local core = ns.core

-- the test helpers (tests/lua/check.lua): write, sh, tmpdir, rmtree
local here = (arg and arg[0] or "tests/bench/bench_memory.lua"):match "^(.*)/[^/]*$" or "."
package.path = here .. "/../lua/?.lua;" .. package.path
local check = require "check"
local write, sh = check.write, check.sh

local skip_long_memory = false
for _, a in ipairs(arg or {}) do if a == "--no-memory-60s" then skip_long_memory = true end end
local exe = os.getenv "NANOSTAGE_EXE" or (ns.library.installation().prefix .. "/bin/nanostage")
local base = check.tmpdir "nanostage-bench-memory"
assert(core.fs_mkdir_p(base .. "/lib/trajectories"))

-- a 60 s raster of the reference stage: ten pairs of 100 mm scans at 50 mm/s,
-- each followed by a 4 mm step (up, then back down) and its 0.5 s settle, and
-- a rest to 60 s (62 segments; at most 64)
local seg = { "  - {kind: dwell, duration: 0.1 s}" }
for _ = 1, 10 do
  for _, dir in ipairs { 1, -1 } do
    seg[#seg + 1] = ("  - {kind: move, axis: x, distance: %d mm, vmax: 50 mm/s, amax: 9.81 m/s2, role: scan}"):format(100 * dir)
    seg[#seg + 1] = ("  - {kind: move, axis: y, distance: %d mm, vmax: 400 mm/s, amax: 6.03 m/s2, role: step}"):format(4 * dir)
    seg[#seg + 1] = "  - {kind: dwell, duration: 0.5 s}"
  end
end
local function raster(rest_s)
  return table.concat({ "kind: trajectory", "name: raster_60s", "settle: 0.5 s", "segments:",
    table.concat(seg, "\n"), ("  - {kind: dwell, duration: %.6f s}"):format(rest_s), "" }, "\n")
end
-- the rest that makes the whole 60 s: measured on the trajectory without it
write(base .. "/lib/trajectories/raster_60s.yaml", raster(0))
write(base .. "/duration.lua", ([[
local ns = require "nanostage"
ns.library.add_path %q
local s = ns.stage "htype_reference"
s:set("trajectory", "raster_60s")
print(s:compile():info().duration)
]]):format(base .. "/lib"))
local d0 = tonumber(sh(("%q run %q"):format(exe, base .. "/duration.lua")):match "[%d.]+")
assert(d0 and d0 < 60, "the raster without its rest: " .. tostring(d0))
write(base .. "/lib/trajectories/raster_60s.yaml", raster(60 - d0))

-- the child scripts: the floor, and the 60 s run
write(base .. "/host.lua", "require 'nanostage'\n")
write(base .. "/compiled.lua", "local ns = require 'nanostage'\nlocal m = ns.stage('htype_reference'):compile()\n")
write(base .. "/long.lua", ([[
local ns = require "nanostage"
ns.library.add_path %q
local mode, dir = ...
local s = ns.stage "htype_reference"
s:set("trajectory", "raster_60s")
local r = s:simulate { stream = mode == "stream" and dir or nil }
if mode ~= "stream" then r:write(dir) end
print(("samples %%d, e_x AL max|.| %%.6f nm"):format(r:stats().samples, r:metrics().e_x.AL.maxabs * 1e9))
]]):format(base .. "/lib"))

-- the peak resident set of a command, MiB, and its output
local function peak(cmd)
  local out = sh(("/usr/bin/time -f 'PEAK %%M' %s"):format(cmd))
  local kb = tonumber(out:match "PEAK (%d+)%s*$")
  assert(kb, "no peak from: " .. cmd .. "\n" .. out)
  return kb / 1024, out
end

local rows = {}
local function row(what, cmd)
  local mib, out = peak(cmd)
  local shown = cmd:gsub("%%", "%%%%") -- the command as a reader types it: nanostage, $B the directory
  for _, p in ipairs { { ("%q"):format(exe), "nanostage" }, { base, "$B" } } do
    shown = shown:gsub(p[1]:gsub("[%^%$%(%)%%%.%[%]%*%+%-%?]", "%%%0"), p[2])
  end
  rows[#rows + 1] = ("| %s | `%s` | %.1f MiB |"):format(what, shown, mib)
  return mib, out
end
row("host and libraries (`require 'nanostage'`)", ("%q run %q"):format(exe, base .. "/host.lua"))
row("the reference stage loaded and compiled", ("%q run %q"):format(exe, base .. "/compiled.lua"))
row("default run (1.717 s, 17 174 samples)", ("%q simulate htype_reference -o %q"):format(exe, base .. "/default"))
row("default run, streamed", ("%q simulate htype_reference --stream -o %q"):format(exe, base .. "/default_stream"))
local _, out = row("60 s at 10 kHz, streamed", ("%q run %q stream %q"):format(exe, base .. "/long.lua", base .. "/long_stream"))
io.stderr:write(out)
if not skip_long_memory then
  _, out = row("60 s at 10 kHz, in memory", ("%q run %q memory %q"):format(exe, base .. "/long.lua", base .. "/long_memory"))
  io.stderr:write(out)
end
print("| run | command ($B: the benchmark's directory) | peak RSS |")
print("|---|---|---|")
for _, r in ipairs(rows) do print(r) end
check.rmtree(base)
