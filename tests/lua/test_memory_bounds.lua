-- Bounded memory (docs/RELIABILITY.md, "Memory"): a run whose recording
-- would exceed NS_REC_MAX_SAMPLES (5e7 samples) or the memory cap is refused
-- before it starts, with the sample count, the duration and the rate; the
-- recording's block is a Lua value counted against the cap (and freed with
-- the run); a long trajectory does not tabulate flatness paths without bound.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

local tmp = check.tmpdir "mem"
local function dwell_lib(name, seconds)
  local dir = ("%s/%s"):format(tmp, name)
  assert(core.fs_mkdir_p(dir .. "/trajectories"))
  check.write(dir .. "/trajectories/" .. name .. ".yaml", ("kind: trajectory\nname: %s\nsource: test\n" ..
    "segments:\n  - {kind: dwell, duration: %g s}\n"):format(name, seconds))
  ns.library.add_path(dir)
end
dwell_lib("dwell_10000s", 10000)
dwell_lib("dwell_4000s", 4000)
dwell_lib("dwell_1s", 1)

-- 10 000 s at 10 kHz: 1e8 samples, refused by count, at once
local s = ns.stage "htype_reference"
s:set("trajectory", "dwell_10000s")
local msg = check.raises({ "10000.0 s at 10000.0 Hz", "more than 50000000 samples", "solver.sample_rate" },
  function() return s:simulate {} end)
check.ok(not msg:find(".lua:", 1, true), "no position inside the package: " .. msg)

-- 4000 s: 4e7 samples, within the count but ~6.8 GB (169 bytes a sample:
-- the signals; the state only on request), beyond the 4 GiB default cap
s:set("trajectory", "dwell_4000s")
check.raises({ "the recording of 40000001 samples", "MiB", "--max-memory" }, function() return s:simulate {} end)

-- the Lua heap holds the recording: a 1 s run adds its block (21 doubles and
-- the phase a sample for the H-type) to what collectgarbage counts, and gives it back
s:set("trajectory", "dwell_1s")
s:set("solver.sample_rate", "1 kHz")
collectgarbage "collect"
local before = collectgarbage "count" * 1024
local run = s:simulate {}
local during = collectgarbage "count" * 1024
local bytes_per_sample = (during - before) / 1001
print(("a 1001-sample run holds %.0f bytes a sample on the Lua heap"):format(bytes_per_sample))
check.ok(bytes_per_sample > 8 * 21, "the recording is counted on the Lua heap")
run = nil
collectgarbage "collect"
collectgarbage "collect"
local after = collectgarbage "count" * 1024
check.ok(after - before < 0.2 * (during - before), "the recording is freed with its run")
check.done "test_memory_bounds"
