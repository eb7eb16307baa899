-- Bad input the other tests leave out (docs/RELIABILITY.md, "Bad-input
-- corpus"): NaN and inf, non-physical bodies, huge and badly encoded stage
-- files, cyclic bases, objects used after their owner is gone, NaN and
-- singular numerics, divergence, the template sandbox, bytecode, and wrong
-- arguments to every core function. Each case asserts the message (with
-- file:line:col where the input is a file) and that the process goes on.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

local tmp = check.tmpdir "rel"
local case = 0
local counts = {} -- class -> cases
local function count(class) counts[class] = (counts[class] or 0) + 1 end

-- a user library holding one stage file (and optional extra files)
local function user_lib(files)
  case = case + 1
  local dir = ("%s/lib%d"):format(tmp, case)
  assert(core.fs_mkdir_p(dir))
  for name, text in pairs(files) do check.write(dir .. "/" .. name, text) end
  ns.library.reset()
  ns.library.add_path(dir)
  return dir
end

local function stage_yaml(params, name, base)
  return ("kind: stage\nname: %s\nbase: %s\nparams:\n%s"):format(name or "bad_stage", base or "htype_reference", params)
end

-- a stage file that must be refused with every substring in subs
local function bad_stage(class, params, subs)
  count(class)
  local dir = user_lib { ["stage.yaml"] = stage_yaml(params) }
  local f = dir .. "/stage.yaml"
  local want = {}
  for i, s in ipairs(subs) do want[i] = (s:gsub("^@", f)) end
  return check.raises(want, function() return ns.stage("bad_stage"):compile() end)
end

-- YAML: NaN, inf, out of range ---------------------------------------------
bad_stage("yaml: NaN/inf/range", "  slider: {mass: .nan}\n", { "@:5:18:", "params.slider.mass", "expected a finite number, found nan" })
bad_stage("yaml: NaN/inf/range", "  slider: {mass: .inf}\n", { "@:5:18:", "params.slider.mass", "found inf" })
bad_stage("yaml: NaN/inf/range", "  slider: {mass: -.inf}\n", { "@:5:18:", "params.slider.mass", "found -inf" })
bad_stage("yaml: NaN/inf/range", "  beam: {mass: .NaN kg}\n", { "@:5:16:", "params.beam.mass" })
bad_stage("yaml: NaN/inf/range", "  beam: {mass: 1e400 kg}\n", { "@:5:16:", "params.beam.mass" })
bad_stage("yaml: NaN/inf/range", "  slider: {inertia: [.nan, 1 kg.m2, 1 kg.m2]}\n", { "@:5:", "params.slider.inertia" })

-- YAML: non-physical bodies ---------------------------------------------------
bad_stage("yaml: negative mass", "  slider: {mass: -12 kg}\n", { "@:5:18:", "params.slider.mass", "expected a mass in (0, inf) kg" })
bad_stage("yaml: negative mass", "  beam: {mass: 0 kg}\n", { "@:5:16:", "params.beam.mass" })
bad_stage("yaml: non-positive-definite inertia", "  slider: {inertia: [1 kg.m2, 1 kg.m2, -1 kg.m2]}\n",
  { "stage 'bad_stage'", "body 'slider'", "inertia tensor is not positive definite" })
bad_stage("yaml: non-positive-definite inertia", "  beam: {inertia: [0 kg.m2, 0 kg.m2, 0 kg.m2]}\n",
  { "stage 'bad_stage'", "body 'beam'", "inertia tensor is not positive definite" })
-- the kernel's own checks, from a description
local function one_body(mass, J)
  return { bodies = { { name = "puck", mass = mass, inertia = J, r0 = { 0, 0, 1e-5 } } },
           trajectory = { segments = { { kind = "dwell", duration = 0.01 } } } }
end
count "numerics: non-physical model"
check.raises({ "body 'puck'", "mass must be positive", "-1 kg" }, core.model, one_body(-1, { 1, 1, 1 }))
count "numerics: non-physical model"
check.raises({ "body 'puck'", "inertia tensor is not positive definite" }, core.model, one_body(1, { 1, -1, 1 }))
count "numerics: non-physical model"
check.raises({ "body 'puck'", "inertia tensor is not symmetric" }, core.model, one_body(1, { 1, 2, 3, 4, 5, 6, 7, 8, 9 }))
count "numerics: non-physical model"
check.raises({ "bodies 'puck'", "mass", "must be finite" }, core.model, one_body(0 / 0, { 1, 1, 1 }))

-- YAML: a huge file, invalid UTF-8, NUL, as library stage files ----------------
local function library_problem(class, text, subs, name)
  count(class)
  local dir = user_lib {}
  local f = check.write(dir .. "/" .. (name or "stage.yaml"), text)
  local probs = ns.library.check(f)
  local all = table.concat(probs, "\n")
  for _, s in ipairs(subs) do
    s = s:gsub("^@", f)
    check.ok(all:find(s, 1, true), ("%s: problems %q lack %q"):format(class, all, s))
  end
  return f
end
do
  count "yaml: huge file"
  local dir = user_lib {}
  local f = dir .. "/huge.yaml"
  local h = assert(io.open(f, "wb"))
  h:write("kind: stage\nname: huge\ntemplate: htype\n")
  local block = ("#"):rep(1 << 20) .. "\n"
  for _ = 1, 17 do h:write(block) end
  h:close()
  local probs = ns.library.check(f)
  check.ok(#probs == 1 and probs[1]:find("file too large", 1, true) and probs[1]:find("16 MiB", 1, true),
    "huge stage file: " .. tostring(probs[1]))
  check.raises({ f .. ":", "file too large" }, ns.stage, "huge") -- an unreadable file stops every use of the library
  check.ok(#ns.library.problems() == 1, "the huge file is one problem of the index")
  os.remove(f)
end
library_problem("yaml: invalid UTF-8 / NUL", "kind: stage\nname: caf\xe9\ntemplate: htype\n", { "@:2:", "UTF-8" })
library_problem("yaml: invalid UTF-8 / NUL", "kind: stage\nname: a\0b\ntemplate: htype\n", { "@:2:8:", "byte 0x00", "without NUL" })
library_problem("yaml: invalid UTF-8 / NUL", "\xef\xbb\xbfkind: stage\nname: ok\ntemplate: htype\nparams: {beam: {mass: \"\xc3\x28\"}}\n",
  { "@:4:", "UTF-8" })
library_problem("yaml: invalid UTF-8 / NUL", "kind: stage\nname: s\ntemplate: htype\n# \xed\xa0\x80 a surrogate\n", { "@:4:" })

-- YAML: references ---------------------------------------------------------
count "yaml: cyclic references"
user_lib { ["a.yaml"] = stage_yaml("  beam: {mass: 20 kg}\n", "tfx_a", "tfx_b"),
           ["b.yaml"] = stage_yaml("  beam: {mass: 21 kg}\n", "tfx_b", "tfx_c"),
           ["c.yaml"] = stage_yaml("  beam: {mass: 22 kg}\n", "tfx_c", "tfx_a") }
check.raises({ "c.yaml:3:7:", "cyclic base chain tfx_a -> tfx_b -> tfx_c -> tfx_a" }, ns.stage, "tfx_a")
count "yaml: cyclic references"
user_lib { ["self.yaml"] = "kind: bearing\nname: tfx_self\nbase: tfx_self_b\n",
           ["self_b.yaml"] = "kind: bearing\nname: tfx_self_b\nbase: tfx_self\n" }
check.raises({ "cyclic base chain" }, ns.library.get, "bearing", "tfx_self")
count "yaml: missing reference"
user_lib { ["s.yaml"] = stage_yaml("  beam: {mass: 20 kg}\n", "tfx_orphan", "htype_referense") }
check.raises({ "s.yaml:3:7:", "unknown stage 'htype_referense'", "did you mean 'htype_reference'" }, ns.stage, "tfx_orphan")
count "yaml: missing reference"
bad_stage("yaml: missing reference", "  trajectory: scan_step_scn\n", { "@:5:", "did you mean 'scan_step_scan'" })
ns.library.reset()

-- Lua: objects used after their owner is gone -------------------------------
do
  count "lua: use after close"
  local m = ns.stage("htype_reference"):compile()
  local eq = assert(m:equilibrium())
  local r = m:simulate(eq.x)
  m = nil
  collectgarbage()
  collectgarbage() -- the run keeps its model
  check.ok(r:ok() and r:stats().samples > 0 and #r:column "e_x" > 0, "a run outlives the collected model variable")
  count "lua: use after close"
  local m2 = ns.stage("htype_reference"):compile()
  local r2 = m2:simulate(eq.x)
  local gc = getmetatable(m2).__gc
  gc(m2)
  gc(m2) -- __gc twice is safe
  check.ok(tostring(m2) == "nanostage.model (closed)", "a closed model prints as closed")
  check.raises({ "model is closed" }, function() return m2:equilibrium() end)
  check.raises({ "model is closed" }, function() return m2:simulate(eq.x) end)
  check.raises({ "model is closed" }, function() return m2:info() end)
  count "lua: use after close"
  check.raises({ "the run's model is closed" }, function() return r2:columns() end)
  check.raises({ "the run's model is closed" }, function() return r2:column "e_x" end)
  check.raises({ "the run's model is closed" }, function() return r2:write_csv(tmp .. "/x.csv", {}) end)
  check.ok(not core.fs_exists(tmp .. "/x.csv"), "nothing written for a closed model")
  count "lua: use after close"
  getmetatable(r).__gc(r)
  getmetatable(r).__gc(r)
  check.raises({ "run is closed" }, function() return r:ok() end)
  check.raises({ "run is closed" }, function() return r:metrics { "e_x" } end)
end

-- Lua: wrong arguments to every core function ---------------------------------
do
  -- every core function and every method, with arguments of the wrong type:
  -- an error or nil, message, never a crash (strings and numbers are left out:
  -- fs_* functions take them as file names)
  local bad_args = { {}, { nil }, { {} }, { true }, { print }, { {}, {} }, { true, {}, true } }
  local skip = { bench_rhs = true, plot = true } -- and proc_*: fork, exit, kill
  local m = ns.stage("htype_reference"):compile()
  local eq = m:equilibrium()
  local r = m:simulate(eq.x)
  local tried = 0
  local function poke(name, fn, self)
    for _, args in ipairs(bad_args) do
      local ok, a, b
      if self then ok, a, b = pcall(fn, self, table.unpack(args, 1, 3)) else ok, a, b = pcall(fn, table.unpack(args, 1, 3)) end
      tried = tried + 1
      if not ok then
        check.ok(type(a) == "string" and #a > 0 and not a:find("attempt to", 1, true), name .. ": message " .. tostring(a))
      end
    end
  end
  for name, fn in pairs(core) do
    if type(fn) == "function" and not skip[name] and not name:match "^proc_" then poke("core." .. name, fn) end
  end
  for _, obj in ipairs { m, r } do
    local mt = getmetatable(obj)
    local methods = mt.__index
    if type(methods) == "table" then
      for name, fn in pairs(methods) do
        if type(fn) == "function" and name ~= "write_csv" then
          poke(name, fn, obj) -- right object, wrong arguments
          local ok, msg = pcall(fn, {}) -- wrong object
          check.ok(not ok and tostring(msg):find("expected", 1, true), name .. " on a plain table: " .. tostring(msg))
        end
      end
    end
  end
  check.ok(tried > 100, "wrong-argument calls tried: " .. tried)
  count "lua: wrong arguments to every API function"
  check.ok(r:ok() and m:equilibrium(), "model and run still work after the wrong calls")
end

-- numerics: NaN, singular, divergence ---------------------------------------
local function pad_model(load, extra)
  local d = {
    bodies = { { name = "puck", mass = 1, inertia = { 1e-3, 1e-3, 1e-3 }, r0 = { 0, 0, 10e-6 } } },
    markers = { { name = "F", body = "puck" } },
    surfaces = { { name = "floor", body = "ground", o = { 0, 0, 0 }, u = { 1, 0, 0 }, n = { 0, 0, 1 } } },
    elements = { { kind = "pad", name = "pad_1", marker = "F", surface = "floor", h0 = 10e-6, load = load },
                 { kind = "gravity", name = "g", body = "puck" } },
    trajectory = { segments = { { kind = "dwell", duration = 0.01 } } },
    operating_point = "F",
  }
  if extra then extra(d) end
  return core.model(d)
end
local linear = { kind = "linear", f0 = 9.81, k0 = 1e6, hr = 10e-6 }
count "numerics: NaN"
check.raises({ "elements 'pad_1'", "F: item 2 is not finite" }, pad_model, { kind = "table", h = { 1e-6, 5e-6, 10e-6 }, F = { 100, 0 / 0, 10 } })
count "numerics: NaN"
check.raises({ "elements 'pad_1'", "h: item 2 is not finite" }, pad_model, { kind = "table", h = { 1e-6, 0 / 0, 10e-6 }, F = { 100, 50, 10 } })
count "numerics: NaN"
check.raises({ "elements 'pad_1'", "d: must be finite" }, pad_model, { kind = "richards", a = 100, b = 1, c = 5, d = 0 / 0 })
count "numerics: NaN"
check.raises({ "k0: must be finite" }, pad_model, { kind = "linear", f0 = 0, k0 = math.huge, hr = 1e-5 })
count "numerics: NaN"
do
  local m = pad_model(linear)
  local x = {}
  for i = 1, 12 do x[i] = 0 end
  x[3] = 0 / 0
  check.raises({ "bad argument #1 to 'simulate'", "state item 3 is not a finite number" }, function() return m:simulate(x) end)
end
count "numerics: NaN"
do -- a Richards law with d = 1e-300: no NaN reaches the result
  local m = pad_model { kind = "richards", a = 100, b = 1, c = 5, d = 1e-300 }
  local eq, err = m:equilibrium()
  check.ok(eq == nil and err:find("static equilibrium not found", 1, true), "Richards d = 1e-300: " .. tostring(err))
end
count "numerics: singular Jacobian"
do -- a puck on one pad: x, y and the rotations have no stiffness
  local eq, err = pad_model(linear):equilibrium()
  check.ok(eq == nil and err:find("static equilibrium not found", 1, true) and err:find("KIN_", 1, true)
    and err:find("Not restrained by any element: body 'puck' along x along y about x about y about z", 1, true),
    "singular equilibrium Jacobian: the free directions named: " .. tostring(err))
end
count "numerics: singular Jacobian"
do
  local x, err = core.solve({ { 1, 2 }, { 2, 4 } }, { 1, 2 })
  check.ok(x == nil and err:find("singular matrix", 1, true), "singular 2x2: " .. tostring(err))
end
count "numerics: divergence"
do -- an angular velocity of 1e300 rad/s: the solver stops with a message
  local m = pad_model(linear)
  local x = {}
  for i = 1, 12 do x[i] = 0 end
  x[10] = 1e300
  local r = m:simulate(x)
  local ok, msg, kind = r:ok()
  check.ok(not ok and kind and msg:find("t = ", 1, true) and msg:find("pad_1", 1, true), "divergence: " .. tostring(msg))
end
count "numerics: touch-down"
do -- thrown at the floor at 1e200 m: a touch-down, not a crash
  local m = pad_model(linear)
  local x = {}
  for i = 1, 12 do x[i] = 0 end
  x[3] = 1e200
  local ok, msg = m:simulate(x):ok()
  check.ok(not ok and msg:find("divergence: body 'puck' is 1e+200 m", 1, true), "far from the floor: " .. tostring(msg))
  x[3], x[9] = 0, -0.05 -- 50 mm/s toward the floor: the 10 µm gap closes
  local kind
  ok, msg, kind = m:simulate(x):ok()
  check.ok(not ok and kind == "touch-down" and msg:find("pad 'pad_1'", 1, true), "touch-down: " .. tostring(msg))
end

-- templates: the sandbox and bytecode ----------------------------------------
do
  ns.template.add_path("fixtures/reliability/templates")
  count "lua: template sandbox"
  check.raises({ "tfx_evil_os.lua:3:", "global 'os'" }, ns.template.load, "tfx_evil_os")
  count "lua: template sandbox"
  check.raises({ "tfx_evil_io.lua:2:", "global 'io'" }, ns.template.load, "tfx_evil_io")
  count "lua: template sandbox"
  check.raises({ "tfx_evil_require.lua:2:", "templates may require only nanostage.builder", "not 'os'" },
    ns.template.load, "tfx_evil_require")
  count "lua: template sandbox"
  check.raises({ "tfx_evil_load.lua:2:", "global 'load'" }, ns.template.load, "tfx_evil_load")
  count "lua: bytecode refused"
  local dir = tmp .. "/tpl"
  assert(core.fs_mkdir_p(dir .. "/topology"))
  check.write(dir .. "/topology/tfx_binary.lua",
    string.dump(load "return { name = 'tfx_binary', doc = 'bytecode', params = {} }"))
  ns.template.add_path(dir)
  check.raises({ "attempt to load a binary chunk (mode is 't')" }, ns.template.load, "tfx_binary")
  count "lua: bytecode refused"
  local f, err = load(string.dump(function() return 1 end))
  check.ok(f == nil and err:find("binary chunk", 1, true), "load() refuses bytecode in the host: " .. tostring(err))
  count "lua: bytecode refused"
  local bc = check.write(tmp .. "/bc.lua", string.dump(function() return 1 end))
  f, err = loadfile(bc)
  check.ok(f == nil and err:find("binary chunk", 1, true), "loadfile() refuses bytecode: " .. tostring(err))
  check.raises({ "binary chunk" }, dofile, bc)
  count "lua: bytecode refused"
  package.path = tmp .. "/?.lua;" .. package.path
  check.raises({ "error loading module 'bc'", "binary chunk" }, require, "bc")
  f = load("return 1 + 1") -- text still loads
  check.ok(f and f() == 2, "load() still takes text")
end

-- the process is alive and well after all of it
local r = ns.stage("htype_reference"):simulate {}
check.ok(r:stats().samples > 1000, "a good run after every bad input")

local classes, total = {}, 0
for k, n in pairs(counts) do classes[#classes + 1] = ("%s %d"):format(k, n); total = total + n end
table.sort(classes)
print("bad-input cases by class: " .. table.concat(classes, "; "))
print(("test_reliability: %d bad-input cases"):format(total))
check.done "test_reliability"
