-- Per-sample accuracy of the default run (docs/TRAJECTORY_AND_METRICS.md,
-- "Accuracy"): every sample of the six motion errors and of the measurement
-- errors at the default tolerances stays within BOUND of the same stage at
-- tolerances x1e-3, on six stages that exercise every source of
-- discontinuity and excitation: trajectory breakpoints (all), a packaging
-- stage, a flatness map under the pads, floor vibration, the continuous servo
-- and the sampled servo (a restart at every controller update). The same
-- holds for each integrator on the reference stage, with BDF's own bound.
local ns = require "nanostage"
local check = require "check"

local BOUND = 0.005e-9     -- m (rad): the default integrator, Adams or ERK
local BOUND_BDF = 0.015e-9 -- BDF's larger error constant at the same tolerances
local SIGNALS = { "e_x", "e_y", "e_z", "e_thx", "e_thy", "e_thz", "e_mx", "e_my", "e_mthz" }

local function stage(name, sets)
  local s = ns.stage(name)
  for _, kv in ipairs(sets or {}) do s:set(kv[1], kv[2]) end
  return s
end

-- the largest |default − tight| over every sample and signal, and where
local function worst(s, integrator)
  local a = s:simulate { integrator = integrator }
  local b = s:simulate { integrator = integrator, tol_scale = 1e-3 }
  local t, w, ws, wt = a:column "t", 0, "-", 0
  for _, n in ipairs(SIGNALS) do
    local ok, ca = pcall(a.column, a, n)
    if ok then
      local cb = b:column(n)
      check.eq(#ca, #cb, n .. " sample count")
      for i = 1, #ca do
        local d = math.abs(ca[i] - cb[i])
        if d > w then w, ws, wt = d, n, t[i] end
      end
    end
  end
  return w, ws, wt
end

local cases = {
  { "htype_reference", stage "htype_reference" },
  { "htype_packaging_original", stage "htype_packaging_original" },
  { "flatness guide_0p5um_wavy", stage("htype_reference", { { "flatness.bs_xy", "guide_0p5um_wavy" } }) },
  { "floor vc_e_floor", stage("htype_reference", { { "environment", "vc_e_floor" } }) },
  { "htype_reference_closed_loop", stage "htype_reference_closed_loop" },
  { "closed loop, sampled 10 kHz", stage("htype_reference_closed_loop",
      { { "servo_options", { mode = "sampled", rate = "10 kHz" } } }) },
}
for _, c in ipairs(cases) do
  local w, s, t = worst(c[2])
  print(("%-30s default  max |default - x1e-3| = %.4f nm (%s at t = %.4f s)"):format(c[1], w * 1e9, s, t))
  check.ok(w <= BOUND, ("%s: %.4f nm at t = %.4f s on %s exceeds %.3f nm"):format(c[1], w * 1e9, t, s, BOUND * 1e9))
end
-- (adams is the default of the first case above)
for _, integ in ipairs { "erk", "bdf_dense", "bdf_klu" } do
  local bound = integ:match "^bdf" and BOUND_BDF or BOUND
  local w, s, t = worst(cases[1][2], integ)
  print(("%-30s %-8s max |default - x1e-3| = %.4f nm (%s at t = %.4f s)"):format(cases[1][1], integ, w * 1e9, s, t))
  check.ok(w <= bound, ("%s with %s: %.4f nm at t = %.4f s on %s exceeds %.3f nm"):format(cases[1][1], integ,
    w * 1e9, t, s, bound * 1e9))
end
check.done "test_per_sample"
