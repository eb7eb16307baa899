-- A stacked XY air-bearing stage (templates/topology/stacked_xy.lua): the
-- scan-step-scan, the phase metrics, and the modes; then the same stage with
-- the y carriage's motor moved off its CoM line.
--   nanostage run examples/stacked_xy.lua [-o DIR]
-- (The 2+1 interferometer layout of this topology comes with the
-- interferometer templates; the errors here are the operating point's motion.)
local ns = require "nanostage"
local modes = require "nanostage.modes"

local stage = ns.stage "stacked_xy_reference"
local out = ns.output "out/stacked_xy"

local run = stage:simulate {}
run:write(out .. "/reference")
print("reference:")
print(run:table())

local result = modes.analyze(stage)
modes.write(out .. "/reference/modes", result)
print(modes.table(result.modes))

local offset = stage:copy()
offset:set("drive.y.dx", "5 mm")
local run2 = offset:simulate {}
run2:write(out .. "/dx_Fy_5mm")
print("y motor 5 mm off the y carriage's CoM line:")
print(run2:table())
print(("wrote %s/{reference,dx_Fy_5mm}/"):format(out))
