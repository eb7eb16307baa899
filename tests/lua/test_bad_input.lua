-- Bad input from the user, each answered by one clear message (what, where,
-- what was expected) with the process alive and no partial result files:
-- YAML stage files, Lua calls with wrong arguments, a touch-down, a solver
-- failure.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

local tmp = check.tmpdir "bad"
local case = 0

-- a user library holding one stage file with the given text; returns its path
local function user_stage(text)
  case = case + 1
  local dir = ("%s/lib%d"):format(tmp, case)
  assert(core.fs_mkdir_p(dir))
  local file = check.write(dir .. "/stage.yaml", text)
  ns.library.reset()
  ns.library.add_path(dir)
  return file
end

local function stage_yaml(params)
  return "kind: stage\nname: bad_stage\nbase: htype_reference\nparams:\n" .. params
end

-- malformed YAML: file:line:col from libyaml
local f = user_stage "kind: stage\nname: bad_stage\nparams: {beam: [1, 2}\n"
local problems = ns.library.check(f)
check.ok(#problems >= 1 and problems[1]:find(f .. ":3:", 1, true), "malformed YAML names file:line: " .. tostring(problems[1]))

-- a wrong type, with the key path and what was found
f = user_stage(stage_yaml "  beam: {mass: heavy}\n")
check.raises({ f .. ":5:", "beam.mass", "heavy" }, ns.stage, "bad_stage")

-- an unknown key, with a suggestion
f = user_stage(stage_yaml "  bb_v: {preloed: 50 N}\n")
check.raises({ f .. ":5:", "preloed", "did you mean 'preload'" }, ns.stage, "bad_stage")

-- a unit that does not convert
f = user_stage(stage_yaml "  slider: {mass: 5 mm}\n")
check.raises({ f .. ":5:", "slider.mass", "cannot convert '5 mm' to kg" }, ns.stage, "bad_stage")

-- an unknown unit
f = user_stage(stage_yaml "  slider: {mass: 5 kilo}\n")
check.raises({ f .. ":5:", "slider.mass" }, ns.stage, "bad_stage")

-- a number out of range
f = user_stage(stage_yaml "  slider: {mass: -5 kg}\n")
check.raises({ f .. ":5:", "slider.mass" }, ns.stage, "bad_stage")

-- a reference to a component that does not exist
f = user_stage(stage_yaml "  bs_v: {bearing: orifice_40mm_5bars}\n")
check.raises({ f .. ":5:", "orifice_40mm_5bars", "did you mean 'orifice_40mm_5bar'" }, ns.stage, "bad_stage")

-- a missing parameter: a move without its acceleration limit
case = case + 1
local dir = ("%s/lib%d"):format(tmp, case)
assert(core.fs_mkdir_p(dir))
check.write(dir .. "/traj.yaml", "kind: trajectory\nname: short\nsegments:\n  - {kind: move, axis: x, distance: 1 mm, vmax: 1 m/s}\n")
check.write(dir .. "/stage.yaml", stage_yaml "  trajectory: short\n")
ns.library.reset()
ns.library.add_path(dir)
check.raises({ dir .. "/traj.yaml:4:5", "segments.1", "a move needs 'amax'" },
  function() return ns.stage("bad_stage"):description() end)

-- a missing template name
f = user_stage "kind: stage\nname: bad_stage\nparams: {}\n"
check.raises({ "template" }, ns.stage, "bad_stage")

ns.library.reset()

-- Lua calls with wrong arguments: a Lua error with a message, never a crash
check.raises({ "bad argument #1", "table expected, got number" }, core.model, 42)
check.raises({ "bodies 'b'", "mass: missing number" }, core.model, { bodies = { { name = "b", inertia = { 1, 1, 1 }, r0 = { 0, 0, 0 } } },
  trajectory = { segments = { { kind = "dwell", duration = 1 } } } })
check.raises({ "no body named 'nowhere'" }, core.model, { markers = { { name = "m", body = "nowhere" } },
  trajectory = { segments = {} } })
local stage = ns.stage "htype_reference"
check.raises({ "no parameter 'beam.mas'", "did you mean 'beam.mass'" }, stage.set, stage, "beam.mas", "1 kg")
check.raises({ "parameter path expected" }, stage.set, stage, 42, "1 kg")
check.raises({ "drive.y.dx", "cannot convert" }, stage.set, stage, "drive.y.dx", "5 kg")
check.raises({ "unknown stage 'htype_refrence'", "did you mean 'htype_reference'" }, ns.stage, "htype_refrence")
check.raises({ "expected a stage name or a table" }, ns.stage, 3)
local model = stage:compile()
check.raises({ "bad argument #1 to 'simulate'", "expected a state of 36 numbers" }, function() return model:simulate { 1, 2, 3 } end)
check.raises({ "nanostage.model expected" }, model.simulate, {}, {})

-- a one-body model on one pad, for touch-down and solver failures
local function pad_model(settings)
  return core.model {
    bodies = { { name = "puck", mass = 1, inertia = { 1e-3, 1e-3, 1e-3 }, r0 = { 0, 0, 10e-6 } } },
    markers = { { name = "F", body = "puck" } },
    surfaces = { { name = "floor", body = "ground", o = { 0, 0, 0 }, u = { 1, 0, 0 }, n = { 0, 0, 1 } } },
    elements = { { kind = "pad", name = "pad_1", marker = "F", surface = "floor", h0 = 10e-6,
                   load = { kind = "linear", f0 = 0, k0 = 1e6, hr = 10e-6 } } },
    trajectory = { segments = { { kind = "dwell", duration = 0.01 } } },
    operating_point = "F",
    settings = settings,
  }
end
local m = pad_model()
local x0 = {}
for i = 1, 12 do x0[i] = 0 end
x0[9] = -0.05 -- 50 mm/s toward the floor: the 10 µm gap closes in 0.2 ms
local run = m:simulate(x0)
local ok, msg, kind, code, what, t = run:ok()
check.ok(not ok and kind == "touch-down" and code == -3 and what == "pad_1", "touch-down is a failure of pad_1")
check.ok(type(t) == "number" and t >= 0 and t < 0.001, "the touch-down's time: " .. tostring(t))
for _, s in ipairs { "pad 'pad_1'", "reached h_min 0.5 µm", "t = 0.000" } do
  check.ok(msg:find(s, 1, true), ("touch-down message %q has %q"):format(msg, s))
end
check.bad = check.bad + 1

-- a solver failure: too few steps allowed
run = pad_model({ max_steps = 2, integrator = "bdf_dense" }):simulate((function()
  local x = {}
  for i = 1, 12 do x[i] = 0 end
  x[3] = 1e-6
  return x
end)())
ok, msg = run:ok()
for _, s in ipairs { "CV_TOO_MUCH_WORK", "t = ", "step size", "largest contribution: element 'pad_1'" } do
  check.ok(not ok and msg:find(s, 1, true), ("solver-failure message %q has %q"):format(msg, s))
end
check.bad = check.bad + 1

-- a failing run leaves no result files: a slider too heavy for its bearings
local exe = os.getenv "NANOSTAGE_EXE"
if exe then
  case = case + 1
  dir = ("%s/lib%d"):format(tmp, case)
  assert(core.fs_mkdir_p(dir))
  check.write(dir .. "/stage.yaml", stage_yaml "  slider: {mass: 400 kg}\n")
  local out = tmp .. "/out_touchdown"
  local p = io.popen(("NANOSTAGE_PATH=%s %s simulate bad_stage -o %s 2>&1"):format(dir, exe, out))
  local text = p:read "a"
  local _, _, code = p:close()
  check.ok(code == 1, "simulate exits with status 1")
  check.ok(text:find("AB_bs_v", 1, true) and text:find("too weak", 1, true) and not text:find("\n.", 1),
    "one message naming the bearing group: " .. text)
  check.ok(not core.fs_exists(out .. "/timeseries.csv") and not core.fs_exists(out .. "/summary.json"),
    "no result file after a failed run")
  check.bad = check.bad + 1
end

check.done "test_bad_input"
