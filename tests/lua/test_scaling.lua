-- Model size: the BDF integrators' difference Jacobian perturbs the bodies of
-- one colour together (kernel/src/transient.c: no body joined to two of a
-- colour), so a Jacobian costs 12 right-hand sides per colour, not one per
-- state; `bdf` picks the dense solver up to NS_BDF_DENSE_MAX_STATES states
-- and KLU above. On the generated train of N carriages (tests/bench/train.lua).
local ns = require "nanostage"
local check = require "check"
local core = ns.core
local train = dofile((arg[0]:match "^(.*)/[^/]*$" or ".") .. "/../bench/train.lua")

-- a chain needs 3 colours (a carriage is joined to the one before and after):
-- 36 right-hand sides a Jacobian for 4 carriages (48 states) and for 8 (96)
local runs = {}
for _, n in ipairs { 4, 8 } do
  for _, integ in ipairs { "bdf_klu", "bdf_dense", "adams" } do
    local d = train(n)
    d.settings.integrator = integ
    local m = core.model(d)
    local eq = assert(m:equilibrium())
    local r = m:simulate(eq.x)
    check.ok(r:ok(), ("train of %d, %s: the run succeeds"):format(n, integ))
    local st = r:stats()
    if integ ~= "adams" then
      check.ok(st.jac_evals > 0, "the BDF run evaluates Jacobians")
      check.eq(st.jac_rhs_evals, 36 * st.jac_evals,
        ("train of %d, %s: 36 RHS a Jacobian (3 colours x 12 states), not %d"):format(n, integ, 12 * n))
    end
    runs[n .. integ] = r
  end
  -- the three integrators agree on the motion errors to their tolerances
  for _, integ in ipairs { "bdf_klu", "bdf_dense" } do
    for _, s in ipairs { "e_x", "e_z", "e_thy" } do
      local a, b = runs[n .. integ]:column(s), runs[n .. "adams"]:column(s)
      local dmax = 0
      for i = 1, #a do dmax = math.max(dmax, math.abs(a[i] - b[i])) end
      check.ok(dmax < 0.05e-9, ("train of %d, %s vs adams, %s: %.3g nm apart (< 0.05)"):format(n, integ, s, dmax * 1e9))
    end
  end
end

-- bdf: dense up to 12 states, KLU above (the run reports what it used)
for _, c in ipairs { { 1, "bdf_dense" }, { 2, "bdf_klu" } } do
  local d = train(c[1])
  d.settings.integrator = "bdf"
  local m = core.model(d)
  local r = m:simulate(assert(m:equilibrium()).x)
  check.eq(r:stats().integrator, c[2], ("bdf on %d states"):format(12 * c[1]))
end
check.eq(ns.stage("htype_reference"):simulate({ integrator = "bdf" }):stats().integrator, "bdf_klu",
  "bdf on the H-type (36 states)")

check.done "test_scaling"
