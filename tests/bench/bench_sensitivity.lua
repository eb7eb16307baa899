-- Benchmark: the cost of CVODES forward sensitivities on the H-type
-- reference (docs/SENSITIVITY.md): the same run (bdf_dense, default
-- tolerances, the scan-step-scan) without sensitivities and with 1, 2 and 4
-- parameters, in one process so that the ratios compare. Writes a Markdown
-- table (-o FILE).
--   build/nanostage run tests/bench/bench_sensitivity.lua [-o FILE.md]
local ns = require "nanostage"
local sens = require "nanostage.sensitivity"

local stage = ns.stage "htype_reference"
for _, p in ipairs { "drive.x.dz", "drive.y.dx", "drive.y.dz" } do stage:set(p, "10 mm") end
local PARAMS = { "drive.y.dx", "drive.x.dz", "drive.y.dz", "flexure.damping_ratio" }
local opts = { integrator = "bdf_dense" }

local rows = {}
local function row(n, r, wall)
  local st = r:stats()
  rows[#rows + 1] = { n = n, wall = wall, steps = st.steps, rhs = st.rhs_evals + st.jac_rhs_evals,
                      srhs = st.sens_rhs_evals or 0 }
end
local t0 = os.clock()
local plain = stage:simulate(opts)
row(0, plain, os.clock() - t0)
for _, n in ipairs { 1, 2, 4 } do
  t0 = os.clock()
  local res = sens.analyze(stage, table.move(PARAMS, 1, n, 1, {}), opts)
  row(n, res.run, os.clock() - t0)
end
local lines = { "| parameters | CPU s | × the plain run | steps | RHS (state + Jacobians) | RHS (sensitivities) |",
                "|---|---|---|---|---|---|" }
for _, r in ipairs(rows) do
  lines[#lines + 1] = ("| %d | %.2f | %.2f | %d | %d | %d |"):format(r.n, r.wall, r.wall / rows[1].wall, r.steps, r.rhs,
    r.srhs)
end
local text = table.concat(lines, "\n") .. "\n"
io.write(text)
local out = ns.output(nil)
if out then
  local ok, e = ns.core.fs_write_atomic(out, text)
  if not ok then error(e, 0) end
end
