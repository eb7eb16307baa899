-- Benchmark: the default H-type run with every integrator at several
-- tolerance scales — wall time, steps, RHS and Jacobian evaluations, ns per
-- RHS evaluation, the overhead (the run's wall time over its RHS evaluations
-- times the cost of one RHS alone) — and the accuracy of each against a
-- tightly converged reference, in one run so the ratios are comparable.
-- Writes a Markdown table.
--   build/nanostage run tests/bench/bench_integrators.lua [-o FILE.md]
local ns = require "nanostage"
local signals = require("nanostage.run").signals

local stage = ns.stage "htype_reference"
local function cols(run)
  local c = {}
  for _, s in ipairs(signals) do c[s] = run:column(s) end
  return c
end
local function maxdiff(a, b)
  local d = 0
  for _, s in ipairs(signals) do
    for i = 1, #a[s] do d = math.max(d, math.abs(a[s][i] - b[s][i])) end
  end
  return d
end

-- the reference: the eighth-order pair at tolerances ×1e-3, and its own
-- uncertainty: its distance from the same pair at ×1e-4
local ref = cols(stage:simulate { integrator = "erk8", tol_scale = 1e-3 })
local ref_uncertainty = maxdiff(cols(stage:simulate { integrator = "erk8", tol_scale = 1e-4 }), ref)

-- cost of one right-hand side at the equilibrium, mid-scan
local model = stage:compile()
local eq = model:equilibrium()
local t_rhs = math.huge
for _ = 1, 3 do t_rhs = math.min(t_rhs, (ns.core.bench_rhs(model, eq.x, 0.3, 200000))) end

local rows = {}
local lines = {
  "| integrator | tolerances | wall s | / default | steps | RHS evals | Jacobians | RHS in Jacobians | guard evals | wall per RHS, µs | overhead | max error vs reference, nm |",
  "|---|---|---|---|---|---|---|---|---|---|---|---|",
}
local default_wall -- adams at ×1, the first row
for _, integ in ipairs { "adams", "bdf_dense", "bdf_klu", "erk", "erk8" } do
  for _, sc in ipairs(integ == "adams" and { 1, 10, 0.1, 0.03 } or { 10, 1, 0.1 }) do
    local best = math.huge
    local run
    for _ = 1, 3 do -- best of three, the machine is shared
      run = stage:simulate { integrator = integ, tol_scale = sc }
      best = math.min(best, run:stats().wall_s)
    end
    local st = run:stats()
    local err = maxdiff(cols(run), ref)
    rows[#rows + 1] = { integ = integ, sc = sc, wall = best, err = err }
    local nrhs = st.rhs_evals + st.jac_rhs_evals
    default_wall = default_wall or best
    lines[#lines + 1] = ("| %s | ×%g | %.3f | %.2f | %d | %d | %d | %d | %d | %.2f | %.2f | %.2e |"):format(integ, sc, best,
      best / default_wall, st.steps, st.rhs_evals, st.jac_evals, st.jac_rhs_evals, st.root_evals, 1e6 * best / nrhs,
      best / (nrhs * t_rhs), err * 1e9)
  end
end
lines[#lines + 1] = ""
lines[#lines + 1] = ("One right-hand side of the H-type (36 states, 18 pads, flexure, 3 motors, 3 gravity): %.0f ns.")
  :format(t_rhs * 1e9)
lines[#lines + 1] = ("The reference (erk8 at ×1e-3) is within %.2e nm of erk8 at ×1e-4."):format(ref_uncertainty * 1e9)

-- the fastest integrator reaching 0.05 nm (0.05 nrad), 1e-3 nm and 1e-4 nm
for _, target in ipairs { 5e-11, 1e-12, 1e-13 } do
  local best
  for _, r in ipairs(rows) do
    if r.err <= target and (not best or r.wall < best.wall) then best = r end
  end
  if best then
    lines[#lines + 1] = ("Fastest within %.3g nm of the reference: %s at tolerances ×%g, %.3f s (%.2f × the default).")
      :format(target * 1e9, best.integ, best.sc, best.wall, best.wall / default_wall)
  end
end
local text = table.concat(lines, "\n") .. "\n"
io.write(text)
local out = ns.output(nil)
if out then assert(ns.core.fs_write_atomic(out, text)) end
