-- Inputs a script gives are checked: a bare number for a quantity whose SI
-- unit is not the one engineers write is refused (not taken as SI:
-- `set("drive.y.dx", 5)` was 5 m and failed later as a touch-down; kg, N, Hz
-- stay bare), an unknown option string is
-- refused with the valid ones and a suggestion (not matched loosely:
-- "decreasing_abs" was taken as "decreasing"; a misspelt statistic read as a
-- missing value), and an equilibrium that
-- cannot be found names its physical cause: the unbalanced body with its
-- force and moment, the pads' gaps and those at touch-down (not a KINSOL
-- return code alone).
local ns = require "nanostage"
local trend = require "nanostage.trend"
local check = require "check"

-- bare numbers: refused for quantities with a dimension, with the fix
local s = ns.stage "htype_reference"
check.raises({ "drive.y.dx", "expected a length with a unit, found 5", "'5 mm', or '5 m' if SI is meant" },
  s.set, s, "drive.y.dx", 5)
check.raises({ "flexure.stiffness[1]", "expected a stiffness with a unit", "'1e+08 N/um', or '1e+08 N/m' if SI" },
  s.set, s, "flexure.stiffness", { 1e8, 1e8, 1e8 })
check.raises({ "trajectory" }, s.set, s, "trajectory", 5)
check.raises({ "flexure.stiffness[2]", "a bare number" }, s.set, s, "flexure.stiffness", { "1e8 N/m", 1e8, "1e8 N/m" })
check.raises({ "drive.y.dx", "a bare number" }, ns.stage,
  { template = "htype", params = { drive = { y = { dx = 0.005 } } } })
check.eq(s:get "drive.y.dx", 0, "a refused value leaves the parameter as it was")
-- what stays accepted: zero, units, dimensionless numbers, and bare numbers
-- where SI is the unit engineers write (kg, N, Hz: not ambiguous)
s:set("beam.mass", 21)
check.eq(s:get "beam.mass", 21, "a bare mass is kg")
s:set("servo_options.bandwidth", 80)
check.eq(s:get "servo_options.bandwidth", 80, "a bare frequency is Hz")
s:set("drive.y.dx", 0)
s:set("drive.y.dx", "5 mm")
check.near(s:get "drive.y.dx", 0.005, 1e-18, "'5 mm' is 0.005 m")
s:set("flexure.damping_ratio", 0.02)
check.eq(s:get "flexure.damping_ratio", 0.02, "a dimensionless number stays bare")

-- a program's SI numbers: stage:set_si, with the same range checks
s:set_si("drive.y.dx", 0.004)
check.eq(s:get "drive.y.dx", 0.004, "set_si takes SI")
check.raises({ "flexure.damping_ratio", "in [0, 1], found 5" }, s.set_si, s, "flexure.damping_ratio", 5)
check.raises({ "stage:set_si: bad argument #2 (number expected, got string)" }, s.set_si, s, "drive.y.dx", "4 mm")

-- unknown option strings: refused with the valid ones and a suggestion
check.raises({ "trend.ordered", "unknown direction 'decreasing_abs'", "did you mean 'decreasing'?" },
  trend.ordered, {}, "p", "decreasing_abs", function() end)
check.raises({ "row 'Δx'", "unknown direction 'magnitude decrasing'", "did you mean 'magnitude decreasing'?" },
  trend.table, { cases = { { metrics = { _info = { signals = {} } } } } },
  { { name = "Δx", path = "p", direction = "magnitude decrasing" } })
check.raises({ "unknown direction 5", "expected increasing, decreasing" }, trend.ordered, {}, "p", 5, function() end)
for _, d in ipairs(trend.directions) do
  check.ok(pcall(trend.ordered, {}, "p", d, function() end), "direction '" .. d .. "' accepted")
end

local analysis = require "nanostage.analysis"
local m = { e_x = { Sca = { maxabs = 2e-9 } } }
check.eq(analysis.value(m, "e_x", "Sca", "maxabs"), 2e-9, "a known statistic")
check.eq(analysis.value(m, "e_y", "Sca", "maxabs"), nil, "an absent signal is nil")
check.raises({ "analysis.value: unknown statistic 'maxabz'", "expected n, min, max, maxabs" }, analysis.value, m,
  "e_x", "Sca", "maxabz")

-- an equilibrium that does not exist: the physical cause
local function unbalanced(msg)
  local f, mo = msg:match "unbalanced by ([%d.e+-]+) N along %a and ([%d.e+-]+) N·m"
  return tonumber(f), tonumber(mo)
end
s = ns.stage "htype_reference"
s:set("bs_v.dx", "300 mm") -- the slider's pads 300 mm beside its centre of mass
local msg = check.raises({ "static equilibrium not found", "body 'slider' is unbalanced by", "gaps from",
  "bearing touch-down (gap ≤ h_min 0.5 µm): 'AB_bs_v_", "cannot carry the load where they are" }, s.equilibrium, s)
local f, mo = unbalanced(msg)
check.ok(f and f > 1, "the unbalanced force is named and substantial: " .. msg)
check.ok(mo and mo >= 0, "the unbalanced moment is named")
check.ok(not msg:find "KIN_LSETUP_FAIL" and not msg:find "returned", "no bare solver return code: " .. msg)

s = ns.stage "htype_reference"
s:set("bb_v.dx", "300 mm") -- the beam's pads 300 mm beside its centre of mass
msg = check.raises({ "static equilibrium not found", "body 'beam' is unbalanced by", "'AB_bb_v" }, s.equilibrium, s)
f = unbalanced(msg)
check.ok(f and f > 1, "the beam's unbalanced force is named: " .. msg)

check.done "test_input_checks"
