-- The sweep of tests/cluster/test_mpi.sh and test_hdf5.sh: six cases (two
-- identical), one of which fails on purpose (its prepare callback raises), the
-- series of e_x and e_y kept, the case table also as HDF5. Prints one line:
-- cases, computed, reused, failed, and the failure's message.
local ns = require "nanostage"
local sweep = require "nanostage.sweep"
local stage = ns.stage "htype_reference"
local dir = ns.output "out" .. "/sw"
local values = { "0 mm", "5 mm", "10 mm", "-20 mm", "0 mm", "15 mm" }
local r = sweep.one(stage, "drive.y.dx", values, {
  dir = dir, series = { "e_x", "e_y" }, hdf5 = "series", tolerate = true, progress = false,
  workers = tonumber(os.getenv "NS_TEST_WORKERS" or "2"),
  prepare = function(_, case)
    if case.values["drive.y.dx"] == "15 mm" then error("planted failure of case " .. case.label, 0) end
  end })
local f = r.failed[1]
print(("cases=%d computed=%d reused=%d failed=%d %s"):format(#r.cases, r.computed, r.reused, #r.failed,
  f and f.message:gsub(" %(on rank %d+, .*%)$", "") or ""))
