-- A single-axis air-bearing slide (templates/topology/single_axis.lua): its
-- equilibrium, a scan and its return, the phase metrics, and its modes.
--   nanostage run examples/single_axis.lua [-o DIR]
local ns = require "nanostage"
local modes = require "nanostage.modes"

local stage = ns.stage "single_axis_reference"
stage:set("drive.dz", "10 mm") -- the motor 10 mm above the carriage's CoM: a pitch moment while accelerating

local eq = stage:equilibrium()
print(("equilibrium: residual %.2e N, rated gaps vertical %.2f um, side %.2f um"):format(eq.residual,
  stage:description().rated_gaps.vertical * 1e6, stage:description().rated_gaps.side * 1e6))

local run = stage:simulate {}
local dir = run:write(ns.output "out/single_axis")
print(run:table())

local result = modes.analyze(stage)
modes.write(dir .. "/modes", result)
print(modes.table(result.modes))
print(("wrote %s/ (timeseries.csv, summary.json, modes/)"):format(dir))
