-- Every integrator gives the same H-type run: the six motion errors at every
-- sample agree within 1e-3 nm (nrad) with a tightly converged reference
-- (explicit Dormand–Prince at tolerances ×0.01, itself converged to 1e-4 nm).
local ns = require "nanostage"
local check = require "check"
local signals = require("nanostage.run").signals

local stage = ns.stage "htype_reference"
local function cols(run)
  local c = {}
  for _, s in ipairs(signals) do c[s] = run:column(s) end
  return c
end
local ref = cols(stage:simulate { integrator = "erk", tol_scale = 0.01 })
for _, v in ipairs { { "erk", 1 }, { "adams", 1e-3 }, { "bdf_dense", 1e-3 }, { "bdf_klu", 1e-3 } } do
  local c = cols(stage:simulate { integrator = v[1], tol_scale = v[2] })
  local d = 0
  for _, s in ipairs(signals) do
    check.ok(#c[s] == #ref[s], "same samples")
    for i = 1, #c[s] do d = math.max(d, math.abs(c[s][i] - ref[s][i])) end
  end
  print(("%-10s tolerances x%-6g max difference %.2e nm"):format(v[1], v[2], d * 1e9))
  check.ok(d < 1e-12, ("%s agrees within 1e-3 nm (got %.3g nm)"):format(v[1], d * 1e9))
end
check.done "test_integrators"
