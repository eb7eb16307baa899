-- Every integrator gives the same H-type run: the six motion errors at every
-- sample agree within 1e-3 nm (nrad) with a tightly converged reference
-- (the eighth-order Dormand–Prince pair, erk8, at tolerances ×0.01: within
-- 2e-7 nm of erk8 at ×1e-4, docs/PERFORMANCE.md), and the two explicit pairs
-- reach their accuracy claims: erk8 at its default tolerances within 1e-5 nm,
-- Dormand–Prince 5(4) at ×0.01 within 1e-4 nm.
local ns = require "nanostage"
local check = require "check"
local signals = require("nanostage.run").signals

local stage = ns.stage "htype_reference"
local function cols(run)
  local c = {}
  for _, s in ipairs(signals) do c[s] = run:column(s) end
  return c
end
local ref = cols(stage:simulate { integrator = "erk8", tol_scale = 0.01 })
for _, v in ipairs { { "erk", 1 }, { "adams", 1e-3 }, { "bdf_dense", 1e-3 }, { "bdf_klu", 1e-3 }, { "erk8", 1, 1e-14 },
  { "erk", 0.01, 1e-13 } } do
  local c = cols(stage:simulate { integrator = v[1], tol_scale = v[2] })
  local d = 0
  for _, s in ipairs(signals) do
    check.ok(#c[s] == #ref[s], "same samples")
    for i = 1, #c[s] do d = math.max(d, math.abs(c[s][i] - ref[s][i])) end
  end
  print(("%-10s tolerances x%-6g max difference %.2e nm"):format(v[1], v[2], d * 1e9))
  local bound = v[3] or 1e-12
  check.ok(d < bound, ("%s at x%g agrees within %g nm (got %.3g nm)"):format(v[1], v[2], bound * 1e9, d * 1e9))
end
check.done "test_integrators"
