-- Tests of the single_axis and stacked_xy topologies and of a user-written
-- template from a user library directory (tests/lua/fixtures/user_lib, found
-- with ns.add_path), with the bad-input cases of docs/USER_TEMPLATES.md.
local ns = require "nanostage"
local modes = require "nanostage.modes"

local check = require "check"
local function exists(path)
  local f = io.open(path, "r")
  if f then f:close() end
  return f ~= nil
end

local tmp = check.tmpdir "test_topologies"

-- each topology builds, balances, simulates its trajectory and writes a run
-- directory; its modes have one rigid mode per motion axis (open loop)
local function topology(name, axes, nelastic)
  local stage = ns.stage(name)
  local eq = stage:equilibrium()
  check.ok(eq.residual < 1e-6, name .. ": equilibrium residual")
  local run = stage:simulate {}
  local dir = run:write(tmp .. "/" .. name)
  check.ok(exists(dir .. "/timeseries.csv") and exists(dir .. "/summary.json"), name .. ": run directory")
  local m = run:metrics()
  check.ok(m.e_z.AL.maxabs ~= nil and m.e_z.AL.maxabs < 1e-6, name .. ": e_z stays below 1 um")
  local r = modes.analyze(stage, { frf = false })
  local rigid = {}
  for _, md in ipairs(r.modes) do
    if md.kind == "rigid" then rigid[#rigid + 1] = md.axis or "?" end
  end
  check.ok(table.concat(rigid, ",") == table.concat(axes, ","), ("%s: rigid modes %s, expected %s"):format(name,
    table.concat(rigid, ","), table.concat(axes, ",")))
  check.ok(#r.modes - #rigid == nelastic, name .. ": elastic mode count")
  check.ok(r.modes[#rigid + 1].frequency_hz > 50, name .. ": first elastic mode above 50 Hz")
  print(("%s: %d samples; rigid %s; first elastic %.2f Hz; AL max|e_x| %.3f nm"):format(name,
    #run:column "t", table.concat(rigid, ","), r.modes[#rigid + 1].frequency_hz, m.e_x.AL.maxabs * 1e9))
  return stage
end

local single = topology("single_axis_reference", { "x" }, 5)
topology("stacked_xy_reference", { "x", "y" }, 10)

-- on its isolators the base adds six modes (~1.5 Hz) and the slide stays a
-- rigid body along x
do
  local s = single:copy()
  s:set("base.mount", "isolated")
  local r = modes.analyze(s, { frf = false })
  check.ok(r.info.nrigid == 1 and r.modes[1].axis == "x", "isolated single axis: one rigid mode along x")
  check.ok(#r.modes == 12, "isolated single axis: 12 modes")
  check.ok(r.modes[2].frequency_hz > 0.5 and r.modes[2].frequency_hz < 5, "isolated single axis: isolator modes near 1.5 Hz")
end

-- a single-axis slide refuses a trajectory that moves y
check.raises({ "single-axis slide moves only x" }, function()
  local s = single:copy()
  s:set("trajectory", "scan_step_scan")
  s:compile()
end)

-- ---- a user template from a user library directory ------------------------
ns.add_path "fixtures/user_lib"

do
  local stage = ns.stage "tripod_slide_demo" -- fixtures/user_lib/stages/, template in .../templates/topology/
  check.ok(stage.template.file:find("fixtures/user_lib/templates/topology/tripod_slide.lua", 1, true) ~= nil, "the user template is found in the user directory")
  local run = stage:simulate {}
  run:write(tmp .. "/tripod_slide_demo")
  check.ok(exists(tmp .. "/tripod_slide_demo/summary.json"), "user template: run directory")
  local r = modes.analyze(stage, { frf = { "motor_x" }, freqs = { 10, 100 } })
  check.ok(r.info.nrigid == 1 and #r.modes == 6, "user template: 1 rigid + 5 elastic modes")
  print(("tripod_slide_demo (user template): %d samples, modes %s Hz"):format(#run:column "t",
    table.concat((function()
      local f = {}
      for i = 2, #r.modes do f[#f + 1] = ("%.1f"):format(r.modes[i].frequency_hz) end
      return f
    end)(), ", ")))
  -- the same template built from a script's table, with a changed parameter
  local s2 = ns.stage { template = "tripod_slide", params = { tripod = { radius = "70 mm" } } }
  check.ok(#s2:compile():modes() == 6, "user template from a table")
end

-- ---- bad input --------------------------------------------------------------

-- a template that errors while building: the message names the file and line
check.raises({ "fixtures/user_lib/templates/topology/bad_build.lua:12:", "attempt to index a nil value" }, function() ns.stage({ template = "bad_build" }):compile() end)
check.raises({ "stage 'bad_build' (template ", "bad_build.lua", "bad_build.lua:12:" }, function()
  modes.analyze(ns.stage { template = "bad_build" })
end)

-- a template whose schema does not validate
local msg = check.raises({ "gap", "unknown type 'lenght'" }, function() ns.stage { template = "bad_schema" } end)
if not msg:find("bad_schema.lua:8:", 1, true) then
  error("the schema error names the template file and line: " .. msg)
end

-- parameters that do not validate against a (user) template's schema
check.raises({ "carriage.mass", "expected a mass" }, function()
  ns.stage { template = "tripod_slide", params = { carriage = { mass = "5 m" } } }
end)

-- modes of a model without a static equilibrium: names the template file
check.raises({ "no_equilibrium.lua", "no static equilibrium" }, function() modes.analyze(ns.stage { template = "no_equilibrium" }) end)
check.raises({ "modes: the model has no static equilibrium" }, function()
  ns.stage({ template = "no_equilibrium" }):compile():modes()
end)

check.done "test_topologies"
