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
local stacked = topology("stacked_xy_reference", { "x", "y" }, 10)

-- metrology (d:metrology, as the H-type's): the run has the readings, the
-- measured DOFs m_* and the measurement errors e_m*, in the CSV too.
-- Reference (first order, docs/INTERFEROMETERS.md §5, test_interferometers):
-- beams fixed on the base at O's height, S built at the nominal pose, so after
-- a move (s_x, s_y) of O a yaw θz of the moving body reads e_mx = s_y θz,
-- e_my = −s_x θz, e_mθz = 0; pitch and roll leak nothing; the second-order
-- remainder is below 2e-12 m + 1.7 (θx² + θy² + θz²) (the cosine terms of a
-- tilted mirror, (D_0 + L_n + 1 m) θ², and the yaw's second order). A single x channel: e_mx = s_y θz = 0
-- (y does not move) to the same remainder.
local function measured(stage, chans, dofs)
  local name = stage.name or "?"
  local run = stage:simulate {}
  local c = {}
  for _, n in ipairs { "x", "y", "e_thx", "e_thy", "e_thz" } do c[n] = run:column(n) end
  for _, n in ipairs(chans) do c[n] = run:column(n) end
  for _, d in ipairs(dofs) do c["m_" .. d], c["e_m" .. d] = run:column("m_" .. d), run:column("e_m" .. d) end
  for _, n in ipairs(chans) do check.ok(c[n] and #c[n] == #c.x, name .. ": reading column " .. n) end
  for _, d in ipairs(dofs) do
    check.ok(c["m_" .. d] and c["e_m" .. d] and #c["e_m" .. d] == #c.x, name .. ": columns m_" .. d .. ", e_m" .. d)
  end
  local dir = run:write(tmp .. "/" .. name .. "_metrology")
  local f = assert(io.open(dir .. "/timeseries.csv"))
  local header = f:read "l"
  f:close()
  for _, n in ipairs(chans) do check.ok(header:find(n .. " [m]", 1, true), name .. ": CSV column " .. n) end
  for _, d in ipairs(dofs) do
    local u = d:sub(1, 2) == "th" and "[rad]" or "[m]"
    check.ok(header:find(("m_%s %s"):format(d, u), 1, true) and header:find(("e_m%s %s"):format(d, u), 1, true),
             name .. ": CSV columns m_" .. d .. ", e_m" .. d)
  end
  check.ok(run:table():find("e_mx [nm]", 1, true), name .. ": the phase table lists the measurement errors")
  local worst, rot, big = 0, 0, 0
  for i = 1, #c.x do
    local th = c.e_thz[i]
    rot = math.max(rot, math.abs(th))
    local tol = 2e-12 + 1.7 * (c.e_thx[i] ^ 2 + c.e_thy[i] ^ 2 + th * th)
    local r = { x = c.e_mx[i] - c.y[i] * th }
    if c.e_my then r.y = c.e_my[i] + c.x[i] * th end
    if c.e_mthz then r.thz = c.e_mthz[i] end
    for _, d in ipairs(dofs) do
      worst = math.max(worst, math.abs(r[d]) / tol)
      big = math.max(big, math.abs(c["e_m" .. d][i]))
    end
  end
  check.ok(worst <= 1, ("%s: e_m within the Abbe (rotation × lever arm) bound (worst ratio %.3g)"):format(name, worst))
  print(("%s: channels %s; max |θz| %.4g nrad, max |e_m| %.4g nm; residual ratio to the bound %.3g"):format(name,
    table.concat(chans, ","), rot * 1e9, big * 1e9, worst))
  return run, c
end

do
  local model = single:compile()
  local chans = model:channels()
  check.ok(#chans == 1 and chans[1].name == "X" and chans[1].body == "ground" and chans[1].mirror_body == "carriage",
           "single axis: channel X on the base (clamped: ground), mirror on the carriage")
  check.near(chans[1].hit[2], 0, 1e-15, "single axis: X through the operating point's y")
  check.near(chans[1].hit[3], 0, 1e-15, "single axis: X at the operating point's height")
  local S = model:solver_matrix()
  check.ok(table.concat(S.dofs, ",") == "x" and table.concat(S.channels, ",") == "X" and #S == 1,
           "single axis: S is 1 × 1 on x")
  check.near(S[1][1], 1, 1e-12, "single axis: m_x = X")
  local _, c = measured(single, { "X" }, { "x" })
  -- a pure translation (no y, no yaw lever): |e_mx| < 1e-12 m throughout
  local worst = 0
  for i = 1, #c.x do worst = math.max(worst, math.abs(c.e_mx[i])) end
  check.ok(worst < 1e-12, ("single axis: pure x translation, max |e_mx| %.3g m < 1e-12 m"):format(worst))
  for i = 1, #c.X, 97 do check.near(c.m_x[i], c.X[i], 1e-18, "single axis: m_x = X") end
end

-- stacked XY: the 2 + 1 layout on the base, mirrors on the y carriage; the
-- general solver reduces to eq. 17, S = [[1, 0, 0], [0, ½, ½], [0, 1/D_b, −1/D_b]]
do
  local model = stacked:compile()
  local chans = model:channels()
  local D_b = stacked:get("metrology.y.beam_spacing") or 0.019
  check.ok(#chans == 3 and chans[1].name == "X" and chans[2].name == "Y1" and chans[3].name == "Y2",
           "stacked XY: channels X, Y1, Y2")
  for _, ch in ipairs(chans) do
    check.ok(ch.body == "ground" and ch.mirror_body == "y_carriage", "stacked XY: " .. ch.name .. " on the base, mirror on the y carriage")
    check.near(ch.hit[3], 0, 1e-15, "stacked XY: " .. ch.name .. " at the operating point's height")
  end
  check.near(chans[2].hit[1], D_b / 2, 1e-15, "stacked XY: Y1 on the +x side")
  check.near(chans[3].hit[1], -D_b / 2, 1e-15, "stacked XY: Y2 on the -x side")
  local S = model:solver_matrix()
  local S17 = { { 1, 0, 0 }, { 0, 0.5, 0.5 }, { 0, 1 / D_b, -1 / D_b } }
  check.ok(table.concat(S.dofs, ",") == "x,y,thz" and table.concat(S.channels, ",") == "X,Y1,Y2", "stacked XY: S rows, columns")
  for i = 1, 3 do
    for j = 1, 3 do
      check.near(S[i][j], S17[i][j], 1e-12 * math.max(1, math.abs(S17[i][j])), ("stacked XY: S[%d][%d] = eq. 17"):format(i, j))
    end
  end
  local _, c = measured(stacked, { "X", "Y1", "Y2" }, { "x", "y", "thz" })
  for i = 1, #c.X, 97 do
    check.near(c.m_x[i], c.X[i], 1e-18, "stacked XY: m_x = X")
    check.near(c.m_y[i], 0.5 * (c.Y1[i] + c.Y2[i]), 1e-17, "stacked XY: m_y = (Y1 + Y2)/2")
  end
end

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
