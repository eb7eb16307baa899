-- The static balance on a vibrating floor (docs/GENERATORS.md, "Onset"): the
-- equilibrium is solved with the ground at rest, and what is reported of it —
-- the pad forces, the SB values of every signal, sample 0 of the run — is
-- that balance, not the stage under a ground displaced by the floor's u(0).
-- Reference: the same stage on the quiet floor (identical to the last digit
-- but for round-off: the floor does not enter the balance), and the run's
-- sample 0 equal to the SB values.
local ns = require "nanostage"
local check = require "check"

local quiet = ns.stage "htype_reference"
local floor = ns.stage "htype_reference"
floor:set("environment", "vc_e_floor")
local eq_q, eq_f = quiet:equilibrium(), floor:equilibrium()
local names = require("nanostage.run").signals
for i, n in ipairs(names) do
  check.near(eq_f.errors[i], eq_q.errors[i], 1e-15, "SB " .. n .. " on VC-E equals the quiet floor's")
end
for k, v in pairs(eq_q.values) do check.near(eq_f.values[k], v, 1e-15, "SB value " .. k) end
local worst = 0
for i, e in ipairs(eq_f.elements) do
  if e.kind == "pad" then
    worst = math.max(worst, math.abs(e.force - eq_q.elements[i].force))
    check.near(e.gap, eq_q.elements[i].gap, 1e-15, "gap of " .. e.name)
  end
end
print(("VC-E floor: pad forces within %.3g N of the quiet floor's balance"):format(worst))
check.ok(worst <= 1e-9, "pad forces balanced as solved")

-- the floor fades in from rest: sample 0 is the balance, the first 0.1 s are
-- smooth (no step), and the floor then moves the stage
local run = floor:simulate {}
local sb = run:equilibrium_report().sb
for _, n in ipairs(names) do
  check.near(run:column(n)[1], sb[n], 1e-15, n .. " sample 0 = SB")
end
local ez, t = run:column "e_z", run:column "t"
local early, late = 0, 0
for i = 1, #t do
  if t[i] <= 0.002 then early = math.max(early, math.abs(ez[i] - ez[1])) end
  if t[i] >= 0.1 and t[i] <= 0.2 then late = math.max(late, math.abs(ez[i] - ez[1])) end
end
print(("e_z moves %.3g nm in the first 2 ms and %.3g nm in 0.1-0.2 s"):format(early * 1e9, late * 1e9))
check.ok(early < 0.05e-9, "no step of the floor at t = 0")
check.ok(late > 0.1e-9, "the floor vibration drives the stage after the ramp")
check.done "test_floor_balance"
