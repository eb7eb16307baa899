-- The randomized Lua-API fuzzer (run by tests/lua/test_api_fuzz.lua in a
-- scratch working directory, so every relative path it makes up lands
-- there): every function of nanostage.core, of the package modules and of
-- the objects they return (model, run, map, vibration, lock, stage, run
-- report) is called with random argument types and values. Each call must
-- return or raise a message that is a string, is no internal error of our
-- Lua code ("x.lua:12: attempt to index ...") and echoes at most a bounded
-- excerpt of a huge argument. A crash, a leak or undefined behaviour is
-- caught by the sanitizers of the build it runs in.
--   NS_FUZZ_SEED=S (default: the clock), NS_FUZZ_CALLS=N (default 6000)
local ns = require "nanostage"
local core = ns.core

local seed = tonumber(os.getenv "NS_FUZZ_SEED") or (os.time() % 1000000)
local ncalls = tonumber(os.getenv "NS_FUZZ_CALLS") or 6000
print(("api fuzz: seed %d, %d calls (NS_FUZZ_SEED=%d reproduces)"):format(seed, ncalls, seed))
math.randomseed(seed)
local R = math.random

local MAX_MESSAGE = 4096        -- bytes of a message, whatever the input
local HUGE = ("A"):rep(1 << 20) -- a huge string argument

-- functions left out, with the reason: they end or fork the process, or
-- signal or wait for other processes (tests/lua/test_api_fuzz.lua §1 tests
-- the pid checks), or they take seconds a call by design
local SKIP = {
  ["core.proc_fork"] = "forks", ["core.proc_exit"] = "ends the process", ["core.proc_kill"] = "signals",
  ["core.proc_wait"] = "waits for children", ["core.bench_rhs"] = "a benchmark",
  ["nanostage.sweep"] = "forks workers", ["nanostage.cli"] = "runs commands",
  ["nanostage.study"] = "runs studies", ["nanostage.api"] = "the checks themselves (called with literals)", ["nanostage.gui.main"] = "serves the GUI until stopped",
  ["nanostage.guispec.write"] = "writes every template's form (tests/gui/test_forms.lua)",
  ["run:write"] = "writes a whole run (seconds each; test_fs, test_host)",
  ["nanostage.run:write_csv"] = "writes a whole run (seconds each; test_fs, test_host)",
}

-- ---- random values --------------------------------------------------------

local WORDS = { "x", "y", "z", "thz", "e_x", "TERM", "displacement", "velocity", "richards", "linear", "table",
  "none", "waviness", "random", "grid", "polynomial", "bearing", "stage", "trajectory", "motor", "servo",
  "environment", "flatness", "isolator", "interferometer", "htype_reference", "single_axis_reference",
  "single_axis", "htype", "aerostatic", "orifice_40mm_5bar", "quiet", "VC-C", "5 mm", "1e400 m", "-3 N", "20 degC",
  "m", "N", "1", "N/m", "kind", "name", "params", "template", "x0", "rigid_tol", "bdf_dense", "erk", "adams",
  "file", "dir", "name.csv", "sub/dir", "out.png", "%s%d%n%%", "nan", "inf", "\0", "\255\254", "é", "" }
local KEYS = { "kind", "name", "params", "template", "x0", "rigid_tol", "n", "seed", "file", "dir", "u", "v", "z",
  "components", "region", "pv", "lambda_min", "preset", "rms", "scale", "quantity", "shape", "h_unit",
  "max_iter", "bodies", "markers", "elements", "surfaces", "trajectory", "settings", "mass", "inertia",
  "load", "model", "a", "b", "c", "d", "h", "F", "title", "series", "x", "y", "integrator", "tol_scale",
  "sample_rate", "bogus_option", 1, 2, 3 }
local NUMBERS = { 0, 1, -1, 2, 0.5, -0.0, 1e-310, 1e308, -1e308, 1 / 0, -1 / 0, 0 / 0, 2 ^ 31 - 1, 2 ^ 31, 2 ^ 32,
  2 ^ 32 - 1, 2 ^ 53, 2 ^ 63, 1e20, 3.7, 100, 1e-6 }
local INTEGERS = { 0, 1, -1, 2, 3, 7, 100, 2147483647, 2147483648, 4294967295, 4294967296, math.maxinteger,
  math.mininteger, -2147483649 }

local objects = {} -- userdata and tables of the package, filled below
local value

local function rstring()
  local k = R(1, 6)
  if k == 1 then return WORDS[R(#WORDS)] end
  if k == 2 then return HUGE end
  if k == 3 then -- random bytes without '/' and '.': no path leaves the scratch directory
    local t = {}
    for i = 1, R(0, 40) do
      local b = R(0, 255)
      if b == 47 or b == 46 then b = 95 end
      t[i] = string.char(b)
    end
    return table.concat(t)
  end
  if k == 4 then return tostring(NUMBERS[R(#NUMBERS)]) end
  if k == 5 then return WORDS[R(#WORDS)] .. " " .. WORDS[R(#WORDS)] end
  return ("x"):rep(R(0, 300))
end

local function rtable(depth)
  local k = R(1, 8)
  local t = {}
  if k == 1 then return t end
  if k == 2 then -- a list of numbers
    for i = 1, R(0, 12) do t[i] = NUMBERS[R(#NUMBERS)] end
    return t
  end
  if k == 3 then -- a table that raises on every read
    return setmetatable(t, { __index = function(_, key) error("fuzz: no field " .. tostring(key), 0) end,
                             __len = function() error("fuzz: no length", 0) end })
  end
  if k == 4 then return setmetatable(t, { __len = function() return math.maxinteger end }) end
  if k == 5 then t.self = t return t end -- a cycle
  for _ = 1, R(1, 6) do t[KEYS[R(#KEYS)]] = value(depth + 1) end
  return t
end

local function rfunction()
  local k = R(1, 3)
  if k == 1 then return function() error("fuzz: boom", 0) end end
  if k == 2 then return function() return value(3) end end
  return function(...) return ... end
end

-- a random value; depth bounds the nesting of tables
function value(depth)
  depth = depth or 0
  local k = R(1, depth > 2 and 6 or 9)
  if k == 1 then return nil end
  if k == 2 then return R(2) == 1 end
  if k == 3 then return INTEGERS[R(#INTEGERS)] end
  if k == 4 then return NUMBERS[R(#NUMBERS)] end
  if k == 5 or k == 6 then return rstring() end
  if k == 7 then return rtable(depth) end
  if k == 8 then return R(3) == 1 and rfunction() or core.null end
  return objects[R(#objects)] or {}
end

-- ---- the targets ----------------------------------------------------------

local targets = {}
-- the functions the suite fuzzes: the core module, the objects' methods and
-- every module of the package (each lua/nanostage/*.lua).
-- NS_FUZZ_ONLY=PATTERN (a Lua pattern on the names below) chooses others.
local ONLY = os.getenv "NS_FUZZ_ONLY"
local TRACE = os.getenv "NS_FUZZ_TRACE" -- print each call before it runs
local function in_scope(name) return not ONLY or name:match(ONLY) ~= nil end
local function add(name, fn, self)
  if not SKIP[name] and in_scope(name) then targets[#targets + 1] = { name = name, fn = fn, self = self } end
end
local function add_module(name, t, self)
  if SKIP[name] then return end
  local keys = {}
  for k, f in pairs(t) do if type(f) == "function" and type(k) == "string" then keys[#keys + 1] = k end end
  table.sort(keys)
  for _, k in ipairs(keys) do add(name .. (self and ":" or ".") .. k, t[k], self) end
end

-- the objects: a compiled stage, its run, a map, a vibration, a lock
local stage = ns.stage "single_axis_reference"
local model = stage:compile()
local eq = model:equilibrium()
local crun = model:simulate(eq.x)
local run = stage:simulate {}
local map = assert(core.map { kind = "waviness", components = { { amplitude = 1e-7, wavelength = 0.1 } } })
local vib = assert(core.vibration { preset = "VC-C" })
local lock = assert(core.proc_lock "fuzz.lock")
objects = { model, crun, map, vib, lock, stage, run, core.null }

add_module("core", core)
for _, obj in ipairs { model, crun, map, vib, lock } do
  local mt = getmetatable(obj)
  add_module(mt.__name or "userdata", mt.__index, obj)
end
add_module("stage", getmetatable(stage).__index, stage)
add_module("run", getmetatable(run).__index, run)
add_module("nanostage", ns)
local pkg = package.searchpath("nanostage.api", package.path):match "^(.*)/api%.lua$"
local modules = {}
for _, f in ipairs(core.fs_list(pkg)) do
  local m = f:match "^(.+)%.lua$"
  if m and m ~= "init" then modules[#modules + 1] = "nanostage." .. m end
end
table.sort(modules)
for _, mod in ipairs(modules) do
  local t = require(mod)
  if type(t) == "table" then add_module(mod, t) end
end

-- ---- the calls --------------------------------------------------------------

local failures = {}
local function fail(what) failures[#failures + 1] = what; io.stderr:write("api fuzz: ", what, "\n") end

local function has_huge(args, n)
  for i = 1, n do
    local a = args[i]
    if a == HUGE then return true end
    if type(a) == "table" then
      for _, x in pairs(a) do if x == HUGE then return true end end
    end
  end
  return false
end

local per, cost = {}, {}
for i = 1, ncalls do
  local c0 = os.clock()
  local t = targets[R(#targets)]
  local args, n = {}, R(0, 4)
  for j = 1, n do args[j] = value() end
  -- a third of the calls on the right object or a plausible first argument
  local ok, msg
  if TRACE then io.stderr:write(("call %d %s\n"):format(i, t.name)) end
  if t.self and R(3) > 1 then
    ok, msg = pcall(t.fn, t.self, table.unpack(args, 1, n))
  else
    ok, msg = pcall(t.fn, table.unpack(args, 1, n))
  end
  per[t.name] = (per[t.name] or 0) + 1
  if TRACE then io.stderr:write(("call %d %s done\n"):format(i, t.name)) end
  if not ok then
    local where = ("call %d %s"):format(i, t.name)
    if type(msg) ~= "string" then
      if not (type(msg) == "table" and getmetatable(msg) and getmetatable(msg).__tostring) then
        fail(where .. ": the error is a " .. type(msg) .. ", not a message")
      end
    elseif msg:find "%.lua:%d+: attempt to " then
      fail(where .. ": internal error: " .. msg:sub(1, 300))
    elseif #msg > MAX_MESSAGE and has_huge(args, n) then
      fail(("%s: a message of %d bytes for a huge argument: %s"):format(where, #msg, msg:sub(1, 200)))
    end
  end
  cost[t.name] = (cost[t.name] or 0) + os.clock() - c0
  if i % 500 == 0 then collectgarbage() end
end
lock:release()

local covered, names = 0, {}
for k in pairs(per) do covered, names[#names + 1] = covered + 1, k end
table.sort(names, function(a, b) return cost[a] > cost[b] end)
for i = 1, math.min(5, #names) do
  print(("api fuzz: %-36s %5d calls, %.2f s"):format(names[i], per[names[i]], cost[names[i]]))
end
print(("api fuzz: %d calls over %d of %d functions, %d failures"):format(ncalls, covered, #targets, #failures))
if #failures > 0 then error(("api fuzz: %d failures (seed %d)"):format(#failures, seed), 0) end
