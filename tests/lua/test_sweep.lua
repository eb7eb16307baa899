-- Sweeps in worker processes: the result table and CSV; an interrupted sweep
-- (stopped after k cases, or a worker killed) resumes and gives the same
-- table as an uninterrupted one; identical cases run once; two sweeps on one
-- directory: the second fails with a clear message; compare and grid.
local ns = require "nanostage"
local core = ns.core
local json = ns.json
local sweep = require "nanostage.sweep"
local check = require "check"

local stage = ns.stage "htype_reference"
local values = { "0 mm", "5 mm", "0 mm" }
local quiet = { progress = false, workers = 2 }
local function opts(dir, extra)
  local o = { dir = dir }
  for k, v in pairs(quiet) do o[k] = v end
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end
local function same(a, b, what)
  check.ok(#a.cases == #b.cases, what .. ": case count")
  for i = 1, #a.cases do
    check.ok(json.encode(a.cases[i].metrics) == json.encode(b.cases[i].metrics), what .. ": case " .. i .. " metrics")
    check.ok(a.cases[i].label == b.cases[i].label, what .. ": labels")
  end
end

-- uninterrupted
local d1 = check.tmpdir "sweep_full"
local full = sweep.one(stage, "drive.y.dx", values, opts(d1))
check.ok(#full.cases == 3 and full.computed == 2 and full.reused == 0, "3 cases, 2 distinct computed")
check.near(full.cases[2].si["drive.y.dx"], 0.005, 1e-15, "SI value recorded")
check.ok(full.cases[1].metrics.e_x.St.maxabs > 0, "metrics present")
check.ok(json.encode(full.cases[1].metrics) == json.encode(full.cases[3].metrics), "identical cases share one run")
local f = assert(io.open(full.csv))
local header = f:read "l"
f:close()
check.ok(header == "case,drive.y.dx,drive.y.dx unit,signal,group,stat,value,unit", "CSV header: " .. header)
-- the parameter as its SI number and unit (values were "0 mm", "5 mm", "0 mm")
local rows = {}
for line in io.lines(full.csv) do rows[#rows + 1] = line end
check.ok(rows[2]:match "^drive%.y%.dx = 0 mm,0,m,e_x," ~= nil, "CSV row: value 0, unit m: " .. rows[2])
local five
for _, r in ipairs(rows) do five = five or r:match "^drive%.y%.dx = 5 mm,([^,]*),m," end
check.ok(tonumber(five) == 0.005, "CSV: 5 mm as 0.005 (m): " .. tostring(five))

-- interrupted after one case, then resumed
local d2 = check.tmpdir "sweep_resume"
local part = sweep.one(stage, "drive.y.dx", values, opts(d2, { stop_after = 1 }))
check.ok(part.interrupted and part.computed == 1, "stopped after one case")
check.ok(not core.fs_exists(d2 .. "/results.csv"), "no CSV for an interrupted sweep")
local resumed = sweep.one(stage, "drive.y.dx", values, opts(d2))
check.ok(resumed.reused == 1 and resumed.computed == 1, "resume computes only the missing case")
same(full, resumed, "resumed = uninterrupted")
local again = sweep.one(stage, "drive.y.dx", values, opts(d2))
check.ok(again.computed == 0 and again.reused == 2, "a finished sweep recomputes nothing")
same(full, again, "re-run = uninterrupted")

-- a worker killed mid-case: the sweep reports it by label; the re-run recomputes that case only
local d3 = check.tmpdir "sweep_kill"
local msg = check.raises({ "1 of 2 cases failed", "drive.y.dx = 5 mm", "worker crashed (signal 9)" }, sweep.one,
  stage, "drive.y.dx", values, opts(d3, { prepare = function(_, case)
    if case.label:match "5 mm" then core.proc_kill(core.proc_getpid(), "KILL") end
  end }))
check.ok(msg:find(d3, 1, true), "the message names the sweep directory")
local healed = sweep.one(stage, "drive.y.dx", values, opts(d3))
check.ok(healed.computed == 1 and healed.reused == 1, "after a crash only the failed case reruns")
same(full, healed, "healed = uninterrupted")

-- a case that raises: its message comes back
local d4 = check.tmpdir "sweep_err"
check.raises({ "drive.y.dx = 5 mm: boom in the worker" }, sweep.one, stage, "drive.y.dx", { "0 mm", "5 mm" },
  opts(d4, { prepare = function(_, case) if case.label:match "5 mm" then error("boom in the worker", 0) end end }))

-- two sweeps on one directory: the second fails at once (here: the lock held by this process)
local lock = assert(core.proc_lock(d1 .. "/.lock"))
check.raises({ "sweep directory '" .. d1 .. "' is in use by another sweep", "held by another process" }, sweep.one,
  stage, "drive.y.dx", values, opts(d1))
-- and from another nanostage process
local exe = os.getenv "NANOSTAGE_EXE"
if exe then
  local script = check.write(d4 .. "/other.lua", ([[
local ns = require "nanostage"
require("nanostage.sweep").one(ns.stage "htype_reference", "drive.y.dx", { "0 mm" }, { dir = %q, progress = false })
]]):format(d1))
  local p = io.popen(("NANOSTAGE_NO_TRACEBACK=1 %q run %q 2>&1; echo rc=$?"):format(exe, script))
  local out = p:read "a"
  p:close()
  check.ok(out:find("is in use by another sweep", 1, true) and out:find("rc=1", 1, true), "second process: " .. out)
end
lock:release()
check.ok(sweep.one(stage, "drive.y.dx", values, opts(d1)).reused == 2, "free again after release")

-- compare and grid: labels, values and order
local cmp = sweep.compare(stage, { { "nonlinear", {} }, { "constant", { ["pads.model"] = "constant" } } },
  opts(check.tmpdir "sweep_cmp", { series = { "e_x" } }))
check.ok(cmp.cases[1].label == "nonlinear" and cmp.cases[2].label == "constant", "compare labels in order")
check.ok(cmp.cases[1].series.e_x.t[1] == 0 and #cmp.cases[1].series.phases > 3, "series kept")
-- the series live in cases/<id>.h5, not in the case's JSON
do
  local id = cmp.cases[1].id
  local jf = assert(io.open(cmp.dir .. "/cases/" .. id .. ".json"))
  local text = jf:read "a"
  jf:close()
  check.ok(not text:find('"series"', 1, true), "no series in the case JSON")
  local node = assert(core.h5_read(cmp.dir .. "/cases/" .. id .. ".h5"))
  check.ok(node.attrs.format == sweep.SERIES_FORMAT and node.groups.series.groups.e_x.datasets.v.attrs.unit == "m",
    "series file: format and unit")
  local v = node.groups.series.groups.e_x.datasets.v.data
  check.ok(#v == #cmp.cases[1].series.e_x.v and v[#v] == cmp.cases[1].series.e_x.v[#v], "series read back whole")
end
check.ok(cmp.cases[1].metrics.e_x.Sca.maxabs ~= cmp.cases[2].metrics.e_x.Sca.maxabs, "variants differ")
local grid = sweep.grid(stage, { ["drive.y.dx"] = { "0 mm" }, ["drive.y.dz"] = { "0 mm", "5 mm" } },
  opts(check.tmpdir "sweep_grid", { workers = 1 }))
check.ok(#grid.cases == 2 and grid.cases[2].label == "drive.y.dx = 0 mm, drive.y.dz = 5 mm", "grid labels")
check.ok(json.encode(grid.cases[1].metrics) == json.encode(full.cases[1].metrics), "grid case = sweep case")

-- bad arguments
check.raises({ "sweep.one: bad argument #3" }, sweep.one, stage, "drive.y.dx", {})
check.raises({ "no parameter 'drive.y.dq'" }, sweep.one, stage, "drive.y.dq", { "1 mm" }, opts(check.tmpdir "sw_bad"))

check.done "test_sweep"
