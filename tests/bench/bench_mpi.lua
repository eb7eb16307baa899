-- Benchmark: the throughput of one 8-case sweep of the reference stage with
-- 1 and 2 forked workers and on 1+1 and 1+2 MPI ranks (rank 0 hands out,
-- the others compute), measured in one run so that the ratios are
-- comparable, and the MPI layer's cost per case (1+1 ranks against 1 forked
-- worker: the same one process computing). Each configuration is a fresh
-- `nanostage run` of this script with --sweep; the sweep's own wall time is
-- reported apart from the process's (mpirun's start-up). Prints a Markdown
-- table for docs/PERFORMANCE.md.
--   build/nanostage run tests/bench/bench_mpi.lua
local ns = require "nanostage"
local core = ns.core
local sweep = require "nanostage.sweep"

local args = rawget(_G, "arg") or {}
local function values()
  local v = {}
  for i = 1, 8 do v[i] = ("%g mm"):format(i) end
  return v
end

-- the measured sweep, in a child: --sweep DIR WORKERS
if args[1] == "--sweep" then
  local t0 = core.proc_clock()
  local r = sweep.one(ns.stage "htype_reference", "drive.y.dx", values(),
    { dir = args[2], workers = tonumber(args[3]), progress = false })
  print(("wall=%.6f cases=%d computed=%d"):format(core.proc_clock() - t0, #r.cases, r.computed))
  return
end

local exe = os.getenv "NANOSTAGE_EXE" or (ns.library.installation().prefix .. "/bin/nanostage")
local script = debug.getinfo(1, "S").source:sub(2)
local base = ("/tmp/nanostage-bench-mpi.%d"):format(core.proc_getpid())
assert(core.fs_mkdir_p(base))
local env = "OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_plm=isolated "
  .. "OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"

local function run(name, cmd)
  local t0 = core.proc_clock()
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read "a"
  p:close()
  local total = core.proc_clock() - t0
  local wall, n, computed = out:match "wall=([%d.]+) cases=(%d+) computed=(%d+)"
  assert(wall and tonumber(computed) == 8, name .. ": " .. out)
  return { name = name, wall = tonumber(wall), total = total, cases = tonumber(n) }
end

local configs = {
  run("1 forked worker", ("%q run %q --sweep %s/f1 1"):format(exe, script, base)),
  run("2 forked workers", ("%q run %q --sweep %s/f2 2"):format(exe, script, base)),
  run("MPI 1+1 ranks", ("%s mpirun --oversubscribe -n 2 %q run %q --sweep %s/m1 0"):format(env, exe, script, base)),
  run("MPI 1+2 ranks", ("%s mpirun --oversubscribe -n 3 %q run %q --sweep %s/m2 0"):format(env, exe, script, base)),
}
local one = configs[1].cases / configs[1].wall
print "| configuration | sweep wall | cases/s | vs 1 forked worker | process wall (start-up included) |"
print "|---|---|---|---|---|"
for _, c in ipairs(configs) do
  local rate = c.cases / c.wall
  print(("| %s | %.2f s | %.3f | %.2f× | %.2f s |"):format(c.name, c.wall, rate, rate / one, c.total))
end
local per = (configs[3].wall - configs[1].wall) / configs[1].cases
print(("MPI layer per case (1+1 ranks − 1 forked worker, 8 cases): %+.1f ms = %+.1f %% of a case (%.0f ms)")
  :format(1e3 * per, 100 * per / (configs[1].wall / configs[1].cases), 1e3 * configs[1].wall / configs[1].cases))
print(("mpirun start-up and finish (process − sweep, 1+2 ranks): %.2f s"):format(configs[4].total - configs[4].wall))
print(("cores: %d; load average at the end: %s"):format(core.proc_nproc(),
  (io.open "/proc/loadavg":read "a"):match "^(%S+ %S+ %S+)"))
os.execute("rm -rf " .. base)
