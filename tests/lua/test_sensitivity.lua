-- CVODES forward sensitivities of a stage (nanostage.sensitivity,
-- docs/SENSITIVITY.md) against central finite differences of full runs, and
-- the refusals of bad input in the run's error convention.
--
-- The FD check: htype_reference at an asymmetric design (drive.x.dz,
-- drive.y.dx and drive.y.dz at 10 mm: at the symmetric reference every even
-- metric's gradient is zero), BDF with every tolerance ×1e-2 (rtol 1e-10)
-- for both; FD = (M(p + h) − M(p − h))/2h by stage:set with h = 0.1 mm
-- (1e-2 of the parameter's scale, 10 mm). For each of the signals the
-- parameter moves, every smooth metric (mean, std, rms of Sca, Scw, St, PE):
--   |CVODES − FD| ≤ 1e-4·|FD| + 1e-6·M_signal
-- (M_signal: the signal's largest |gradient|, the floor of a gradient that is
-- zero by symmetry); the signals it does not move have gradients below
-- 1e-5 of the others' in both.
local ns = require "nanostage"
local sens = require "nanostage.sensitivity"
local errors = require "nanostage.errors"
local check = require "check"

local base = ns.stage "htype_reference"
for _, p in ipairs { "drive.x.dz", "drive.y.dx", "drive.y.dz" } do base:set(p, "10 mm") end
local opts = { integrator = "bdf_dense", tol_scale = 1e-2 }

-- the parameter's model fields: the y motor's acting point, x component, weight 1
local par = sens.parameter(base, "drive.y.dx")
check.eq(#par.targets, 1, "drive.y.dx moves one field")
check.ok(par.targets[1].kind == "marker.p" and par.targets[1].object == "motor_y" and par.targets[1].comp == 0,
         "the y motor's marker, x")
check.near(par.targets[1].weight, 1, 1e-9, "weight 1")
check.eq(par.pbar, 0.01, "its scale: the nominal 10 mm")
local dz = sens.parameter(base, "drive.x.dz")
check.ok(#dz.targets == 2 and dz.targets[1].comp == 2, "drive.x.dz moves both x motors' z")

local result = sens.analyze(base, { "drive.y.dx" }, opts)
local h = 1e-2 * par.pbar
local fd = {}
for _, sg in ipairs { 1, -1 } do
  local s = base:copy()
  s:set_si("drive.y.dx", par.nominal + sg * h)
  fd[sg] = s:simulate(opts):metrics()
end
local moved, still = { "e_x", "e_thz", "e_mx", "e_my" }, { "e_y", "e_mthz" }
local worst, mparam = 0, 0
print(("%-8s %-4s %-5s %14s %14s %9s"):format("signal", "grp", "stat", "CVODES", "FD", "rel.diff"))
for _, sig in ipairs(moved) do
  local M = 0
  for _, g in ipairs(sens.groups) do
    for _, st in ipairs(sens.stats) do
      M = math.max(M, math.abs((fd[1][sig][g][st] - fd[-1][sig][g][st]) / (2 * h)))
    end
  end
  mparam = math.max(mparam, M)
  for _, g in ipairs(sens.groups) do
    for _, st in ipairs(sens.stats) do
      local want = (fd[1][sig][g][st] - fd[-1][sig][g][st]) / (2 * h)
      local got = result.gradients["drive.y.dx"][sig][g][st]
      local err = math.abs(got - want)
      print(("%-8s %-4s %-5s %+14.6e %+14.6e %9.2e"):format(sig, g, st, got, want, err / math.abs(want)))
      worst = math.max(worst, err / (1e-4 * math.abs(want) + 1e-6 * M))
      check.ok(err <= 1e-4 * math.abs(want) + 1e-6 * M,
               ("∂%s %s %s/∂drive.y.dx: CVODES %.6e, FD %.6e"):format(sig, g, st, got, want))
    end
  end
end
print(("worst |CVODES − FD| / tolerance: %.3f"):format(worst))
for _, sig in ipairs(still) do
  for _, g in ipairs(sens.groups) do
    local got = result.gradients["drive.y.dx"][sig][g].rms
    local want = (fd[1][sig][g].rms - fd[-1][sig][g].rms) / (2 * h)
    check.ok(math.abs(got) <= 1e-5 * mparam and math.abs(want) <= 1e-5 * mparam,
             ("%s %s rms: no first-order effect (CVODES %.3g, FD %.3g)"):format(sig, g, got, want))
  end
end
-- the per-sample series and the files
local series = result.run.core:sensitivity("drive.y.dx", "e_x")
check.eq(#series, #result.run:column "t", "∂e_x/∂p at every sample")
local dir = check.tmpdir "sens"
local files = sens.write(result, base, dir)
check.ok(#files == 2 and check.read(dir .. "/sensitivity.csv"):match "^parameter,signal,group,stat,gradient_si",
         "sensitivity.csv")
local doc = ns.json.decode(check.read(dir .. "/sensitivity.json"))
check.near(doc.gradients["drive.y.dx"].e_x.PE.std, result.gradients["drive.y.dx"].e_x.PE.std, 0, "the JSON's gradient")
check.contains(sens.table(result, base), { "∂/∂ drive.y.dx (nominal 10 mm), per mm:", "PE mean", "e_θz" }, "the table")
check.rmtree(dir)

-- bad input: each an input error object naming the parameter
local function refuses(subs, paths, o)
  local ok, e = pcall(sens.analyze, base, paths, o)
  check.ok(not ok and errors.is(e) and e.kind == "input", ("%s: an input error (%s)"):format(paths[1], tostring(e)))
  check.contains(tostring(e), subs, paths[1])
end
refuses({ "no parameter 'drive.x.dzz'", "did you mean 'drive.x.dz'" }, { "drive.x.dzz" })
refuses({ "no body named 'slidr'", "did you mean 'body.mass:slider'" }, { "body.mass:slidr" })
refuses({ "KIND:OBJECT[COMP] with KIND one of", "pad.c" }, { "pad.stiffness:AB_bs_h_1" })
refuses({ "'drive.x.motor' is a string, expected a number" }, { "drive.x.motor" })
refuses({ "metrology.x.dz", "sensors.interferometers[1].mirror.pose.p[3]", "which a run cannot move" },
  { "metrology.x.dz" })
refuses({ "given twice" }, { "drive.x.dz", "drive.x.dz" })
refuses({ "sensitivities need a CVODES integrator", "erk", "ARKODE" }, { "drive.x.dz" }, { integrator = "erk" })
check.raises({ "no parameters" }, sens.analyze, base, {})
check.done "test_sensitivity"
