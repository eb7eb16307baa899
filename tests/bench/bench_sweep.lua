-- Benchmark: `nanostage study all` wall time from scratch (target ≤ 60 s on
-- the 2-core machine) with each study's time, and the throughput of one sweep
-- with 1 worker against 2 workers (target ≥ 1.8×), measured in one run so
-- the ratios are comparable. Prints a Markdown table (for docs/PERFORMANCE.md).
--   build/nanostage run tests/bench/bench_sweep.lua [-o DIR]
local ns = require "nanostage"
local core = ns.core
local sweep = require "nanostage.sweep"

local exe = os.getenv "NANOSTAGE_EXE" or (ns.library.installation().prefix .. "/bin/nanostage")
local base = ns.output(("/tmp/nanostage-bench-sweep.%d"):format(core.proc_getpid()))
assert(core.fs_mkdir_p(base))

local function sh(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read "a"
  p:close()
  return out
end

-- the sweep: 8 distinct cases of the reference stage
local stage = ns.stage "htype_reference"
local values = {}
for i = 1, 8 do values[i] = ("%g mm"):format(i) end
local rows = {}
local rate = {}
for _, w in ipairs { 1, 2 } do
  local t0 = core.proc_clock()
  local r = sweep.one(stage, "drive.y.dx", values, { dir = ("%s/sweep_w%d"):format(base, w), workers = w, progress = false })
  local el = core.proc_clock() - t0
  rate[w] = #r.cases / el
  rows[#rows + 1] = ("| sweep of 8 cases, %d worker%s | %.2f s | %.3f cases/s |"):format(w, w == 1 and "" or "s", el, rate[w])
end

-- study all from scratch
local t0 = core.proc_clock()
local out = sh(("%q study all -o %q"):format(exe, base .. "/studies"))
local total = core.proc_clock() - t0
local per = {}
for id, s in out:gmatch "(S%d+): [^\n]- in ([%d.]+) s" do per[#per + 1] = ("%s %s s"):format(id, s) end

print "| measurement | wall | throughput |"
print "|---|---|---|"
for _, r in ipairs(rows) do print(r) end
print(("| speed-up, 2 workers / 1 worker | | **%.2f×** (target ≥ 1.8×) |"):format(rate[2] / rate[1]))
print(("| `nanostage study all` from scratch | **%.1f s** (target ≤ 60 s) | %s |"):format(total, table.concat(per, ", ")))
print(("cores: %d; load average at the end: %s"):format(core.proc_nproc(), (sh "cat /proc/loadavg"):match "^(%S+ %S+ %S+)"))
