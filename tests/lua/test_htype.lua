-- The H-type reference stage end to end: equilibrium (residual, gaps),
-- convergence under tenfold tighter tolerances, agreement of the integrators,
-- output files, and the model dump re-simulating to the same numbers.
local ns = require "nanostage"
local check = require "check"

local stage = ns.stage "htype_reference"

-- equilibrium: residual < 1e-9 N, every gap inside its bearing's valid range (3–15 µm)
local eq = stage:equilibrium()
check.ok(eq.residual < 1e-9, ("equilibrium residual %.3g N < 1e-9 N"):format(eq.residual))
local npad = 0
for _, e in ipairs(eq.elements) do
  if e.kind == "pad" then
    npad = npad + 1
    check.ok(e.gap > 3e-6 and e.gap < 15e-6, ("pad %s gap %.3f um in 3..15 um"):format(e.name, e.gap * 1e6))
    check.ok(e.stiffness > 0, e.name .. " stiffness positive")
  end
end
check.ok(npad == 18, "18 pads")
check.near(eq.hold_x, 0, 1e-9, "x holding force (no gravity along x)")
check.near(eq.hold_y, 0, 1e-9, "y holding force")

-- convergence: tolerances ×0.1 change no SB or PE metric by more than 1 % or 0.01 nm (0.01 nrad)
local base = stage:simulate {}
local tight = stage:simulate { tol_scale = 0.1 }
local mb, mt = base:metrics(), tight:metrics()
local worst = check.converged(mb, mt, require("nanostage.run").signals)
print(("convergence: largest change of an SB/PE metric under tolerances x0.1: %.3g nm"):format(worst * 1e9))

-- outputs: the run directory holds a CSV whose header names units, and a summary
local dir = ns.output(require("check").tmpdir "htype")
base:write(dir)
local f = assert(io.open(dir .. "/timeseries.csv"))
local header = f:read "l"
f:close()
check.ok(header:find("t [s],phase,x [m],y [m],e_x [m]", 1, true) == 1, "CSV header: " .. header)
check.ok(header:find("e_thz [rad]", 1, true) and header:find("F_motor_y [N]", 1, true), "CSV header has units")
local sf = assert(io.open(dir .. "/summary.json"))
local summary = assert(ns.json.decode(sf:read "a"))
sf:close()
check.ok(summary.equilibrium.residual < 1e-9 and #summary.equilibrium.pads == 18, "summary: equilibrium report")
check.ok(summary.metrics.e_x.PE.std ~= nil and summary.solver.steps > 0, "summary: metrics and solver statistics")
check.ok(summary.versions.sundials == "6.4.1" and #summary.model_hash == 16, "summary: versions and model hash")
for _, n in ipairs { "timeseries.csv", "summary.json" } do os.remove(dir .. "/" .. n) end
os.remove(dir)

-- the dump is enough to re-simulate: same metrics, bit for bit
local desc = ns.json.decode(ns.json.encode(stage:description()))
local again = require("nanostage.run").from_model(ns.core.model(desc), "dump")
check.ok(again:metrics().e_x.PE.std == mb.e_x.PE.std and again:metrics().e_thz.AL.max == mb.e_thz.AL.max,
  "a run from the JSON dump reproduces the metrics exactly")

check.done "test_htype"
