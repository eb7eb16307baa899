-- The H-type reference stage on the paper's scan-step-scan, open loop: the
-- static equilibrium, the motion errors of the operating point by phase, and
-- the run directory (timeseries.csv, summary.json).
--   nanostage run examples/htype_baseline.lua -o out/htype_baseline
local ns = require "nanostage"

local stage = ns.stage "htype_reference"
local run = stage:simulate {}
local dir = run:write(ns.output "out/htype_baseline")

local eq = run:equilibrium_report()
local lo, hi = math.huge, -math.huge
for _, p in ipairs(eq.pads) do lo, hi = math.min(lo, p.gap), math.max(hi, p.gap) end
print(("static equilibrium: residual %.2e N after %d Newton iterations; %d pads, gaps %.3f to %.3f um")
  :format(eq.residual, eq.iterations, #eq.pads, lo * 1e6, hi * 1e6))
print()
print(run:table())
print()
local st = run:stats()
print(("%d samples at 10 kHz; %s: %d steps, %d RHS evaluations, %.3f s; results in %s/")
  :format(st.samples, st.integrator, st.steps, st.rhs_evals + st.jac_rhs_evals, st.wall_s, dir))
