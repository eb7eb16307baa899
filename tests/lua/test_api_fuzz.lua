-- The Lua API against hostile calls: the regressions found by hand (a pid
-- that wrapped to -1, an option list without its NULL end, a leak when an
-- options table raises), then a randomized fuzzer that calls every function
-- of nanostage.core, of the package modules and of the userdata methods with
-- random argument types and values. Run under ASan in CI (build-asan): a
-- crash, a leak or undefined behaviour fails the suite. The seed is printed;
-- NS_FUZZ_SEED=S reproduces a run, NS_FUZZ_CALLS=N sets its length.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

-- 1. proc_kill / proc_wait: a pid outside (0, INT_MAX] is refused, never
-- truncated to 32 bits (4294967295 was kill(-1): every process of the user).
-- Probed safely: 2^32 + the pid of a child of ours wrapped to that child, so
-- the old code killed only the child (and reaped it with proc_wait).
local child = assert(core.proc_fork(function() -- the child waits to be killed, at most 20 s
  local t0 = core.proc_clock()
  while core.proc_clock() - t0 < 20 do end
  return 0
end))
check.raises({ "proc_kill", "pid must be an integer in 1 .. 2147483647" }, core.proc_kill, (1 << 32) + child, "KILL")
check.raises({ "proc_wait", "pid must be an integer in 1 .. 2147483647" }, core.proc_wait, (1 << 32) + child, true)
check.eq(core.proc_wait(child, true), nil, "the child was not signalled")
check.ok(core.proc_kill(child, "KILL"), "the child by its own pid")
local pid, how, sig = core.proc_wait(child)
check.ok(pid == child and how == "signal" and sig == 9, "the child ended by SIGKILL")
for _, bad in ipairs { -1, 0, math.mininteger, -(1 << 32) } do
  check.raises({ "proc_kill", "pid must be an integer in 1 .. 2147483647" }, core.proc_kill, bad, "KILL")
end
check.raises({ "proc_kill", "number has no integer representation" }, core.proc_kill, 1.5)

-- 2. vib:rms with an unknown direction: an error, not a read past the option list
local v = assert(core.vibration {})
check.raises({ "bad argument #1 to 'rms'", "invalid option 'nope'" }, function() return v:rms("nope") end)
check.raises({ "invalid option 'rz2'" }, function() return v:rms("rz2") end)
check.eq(v:rms("rz"), 0, "rms of a direction at rest")

-- 3. counts and seeds that overflow their C type are refused, not wrapped
for _, desc in ipairs { { n = 1e300 }, { n = 2 ^ 31 }, { n = -1 }, { n = 1.5 }, { seed = -1 }, { seed = 2 ^ 64 } } do
  local k = next(desc)
  check.rejects({ "vibration: '" .. k .. "' must be a whole number" }, core.vibration, desc)
end
check.rejects({ "'n_orifice' must be a whole number" }, core.orifice_curve, { n_orifice = 2 ^ 40 }, { 1e-6 })
check.rejects({ "'seed' must be a whole number" }, core.map,
  { kind = "random", pv = 1e-6, lambda_min = 0.01, seed = -5, region = { 0, 1, 0, 1 } })
check.rejects({ "'max_iter' must be a whole number" }, core.fit_richards, { 1, 2, 3, 4 }, { 4, 3, 2, 1 }, { max_iter = 1e20 })

-- 4. linearize / modes / frf whose options table raises: the error reaches
-- the caller and nothing leaks (ASan's leak check at exit; ~2 KB per call
-- before the fix)
local m = ns.stage("single_axis_reference"):compile()
local raising = setmetatable({}, { __index = function(_, k) error("options: no " .. k, 0) end })
for _ = 1, 20 do
  check.raises({ "options: no x0" }, m.linearize, m, raising)
  check.raises({ "options: no rigid_tol" }, m.modes, m, raising)
end
local long = setmetatable({}, { __len = function() return 2 ^ 40 end })
check.raises({ "x0 must be a state of" }, m.linearize, m, { x0 = long })
check.raises({ "1 .. 1000000 frequencies" }, m.frf, m, "motor_x", {})
check.raises({ "1 .. 1000000 frequencies" }, m.frf, m, "motor_x", long)

-- 5. the classes: unknown option names and wrong option values refused, a
-- method called on something else than its object, a wrong argument type
-- named with its function and argument, a huge input quoted as an excerpt
local stage = ns.stage "single_axis_reference"
check.raises({ "stage:simulate: unknown option 'bogus_option' (options: integrator, sample_rate, sensitivity, state, stream, tol_scale, trajectory)" },
  stage.simulate, stage, { bogus_option = 1 })
check.raises({ "stage:simulate: expected a table of options, got number" }, stage.simulate, stage, 5)
check.raises({ "stage:simulate: tol_scale must be a finite number > 0, got x" }, stage.simulate, stage, { tol_scale = "x" })
check.raises({ "stage:get: called on number, not on a stage (use stage:get(...))" }, stage.get, 5, "x")
check.raises({ "expected a parameter path (a string), got nil" }, stage.get, stage)
check.raises({ "run.simulate: bad argument #1 'stage' (expected a stage, got table)" }, require("nanostage.run").simulate, {})
check.raises({ "run.from_model: bad argument #1 'model' (expected a model (core.model, stage:compile()), got nil)" },
  require("nanostage.run").from_model)
check.raises({ "run.from_model: bad argument #1 'model' (expected a model" }, require("nanostage.run").from_model, v)
-- the modules' functions: the function and the argument named, never "attempt to index"
for _, c in ipairs {
  { "modes.csv: bad argument #1 'modes' (expected a list of modes (model:modes()), got number)", "modes", "csv", 5 },
  { "modes.logspace: bad argument #3 'n' (expected a number, got nil)", "modes", "logspace", 1, 10 },
  { "plot.bode: bad argument #1 'r' (expected a frequency response of model:frf()", "plot", "bode", {}, "x.png" },
  { "plot.time_history: bad argument #1 'items' (expected a non-empty list of runs or sweep cases, got table)",
    "plot", "time_history", {}, "x.png" },
  { "trend.markdown: bad argument #1 't' (expected a trend table of trend.table", "trend", "markdown", "x" },
  { "trend.classify: bad argument #1 'ys' (expected a list of numbers, got table)", "trend", "classify",
    setmetatable({}, { __len = function() return math.maxinteger end }) },
  { "builder.body: bad argument #4 'doc' (expected a string, got nil)", "builder", "body", "1 kg", {} },
  { "bearings.peak_stiffness: bad argument #2 'h_lo' (expected a number, got the string 'x')", "bearings", "peak_stiffness",
    {}, "x", 1 },
  { "bearings.fit: bad argument #1 'b' (expected a table, got nil)", "bearings", "fit" },
  { "schema.describe: bad argument #1 'schema' (expected a table, got the string 'x')", "schema", "describe", "x" },
  { "schema.validate: bad argument #3 'opts' (expected nil or a table, got boolean)", "schema", "validate", {}, {}, true },
  { "report.new: bad argument #1 'title' (expected a string, got table)", "report", "new", {} },
  { "stage.check_builds: bad argument #1 'valid' (expected the valid entries of library.check", "stage", "check_builds", { 1 }, {} },
  { "run.display: bad argument #1 'c' (expected a string, got nil)", "run", "display" },
} do
  local f = require("nanostage." .. c[2])[c[3]]
  check.raises({ c[1] }, f, table.unpack(c, 4))
end
check.raises({ "library.reset: unknown option 'bundeld'" }, ns.library.reset, { bundeld = false })
local huge = ("A"):rep(1 << 20)
for _, call in ipairs {
  function() return ns.stage(huge) end, function() return stage:get(huge) end,
  function() return ns.library.load("bearing", huge) end, function() return ns.add_path(huge) end,
  function() return v:rms(huge) end, function() return m:frf(huge, { 1 }) end,
  function() return core.metrics_runs({ huge }, huge) end,
  function() return require("nanostage.schema").describe({ [huge] = 5 }) end, -- fuzzer seed 11
  function() return require("nanostage.schema").describe({ a = { huge } }) end } do
  local msg = check.raises({ "AAAA" }, call)
  check.ok(#msg < 4096, "a bounded excerpt: " .. #msg .. " bytes")
end
local _, msg = core.fs_mkdir_p(huge)
check.ok(#msg < 4096 and msg:find("AAAA...", 1, true), "fs: a bounded excerpt: " .. #msg .. " bytes")

-- json.encode on hostile tables (found by the fuzzer under ASan: a __len of
-- math.maxinteger looped for ever; a table containing itself recursed)
local json = require "nanostage.json"
check.raises({ "json: cannot encode a table whose length (__len) is not its own" }, json.encode,
  setmetatable({}, { __len = function() return math.maxinteger end }))
local cyc = {}
cyc.self = cyc
check.raises({ "json: cannot encode a table that contains itself" }, json.encode, cyc)
local shared = { 1, 2 }
check.eq(json.encode { a = shared, b = shared }, '{"a":[1,2],"b":[1,2]}', "a shared (not cyclic) part encodes")

-- the layered modules check their arguments (they answered "attempt to
-- index a nil value" before; the fuzzer left them out)
local analysis, rule, errors = require "nanostage.analysis", require "nanostage.rule", require "nanostage.errors"
local results, components, guispec = require "nanostage.results", require "nanostage.components", require "nanostage.guispec"
for _, c in ipairs {
  { "analysis.is_angle: bad argument #1 'signal' (expected a string, got nil)", analysis.is_angle },
  { "analysis.label: bad argument #1 'signal' (expected a string, got number)", analysis.label, 3 },
  { "analysis.decay: bad argument #1 'run' (expected a run (an object with run:column), got table)", analysis.decay, {} },
  { "analysis.value: bad argument #1 'm' (expected a table, got nil)", analysis.value, nil, "e_x", "Sca", "max" },
  { "analysis.spread: bad argument #1 'cases' (expected a list of cases with metrics", analysis.spread, { 1 } },
  { "rule.show: bad argument #1 'c' (expected a table, got nil)", rule.show },
  { "rule.show: bad argument #2 'v' (expected a number, got the string 'x')", rule.show, { "w", fmt = "len" }, "x" },
  { "rule.holds: bad argument #1 'c' (expected a table, got number)", rule.holds, 1 },
  { "rule: check 'w' compares a table with a table", rule.holds, { "w", {}, "<", {} } },
  { "rule.describe: bad argument #1 'f' (expected a finding", rule.describe, { checks = { { "w", 1, "<<", 2 } } } },
  { "errors.kernel: bad argument #1 'context' (expected a string, got nil)", errors.kernel },
  { "errors.fields: bad argument #1 'e' (expected an error object of errors.new, got table)", errors.fields, {} },
  { "results.verify: bad argument #1 'dir' (expected a string, got boolean)", results.verify, true },
  { "results.write: bad argument #2 'files' (expected a list of {name, content}, got number)", results.write, "d", 5 },
  { "components.template: bad argument #1 'kind' (expected a string, got nil)", components.template },
  { "guispec.form: bad argument #1 'name' (expected a string, got number)", guispec.form, 7 },
} do
  check.raises({ c[1] }, c[2], table.unpack(c, 3, 6))
end
check.ok(#check.raises({ "no template declares the component kind 'AAAA" }, components.template, huge) < 4096,
  "components.template: a bounded excerpt of a huge kind")

-- run:metrics with a names table whose length raises: the column buffer is
-- collected, not leaked (LeakSanitizer found 124 kB a call: seed 880560)
do
  local m = ns.stage("single_axis_reference"):compile()
  local r = m:simulate(m:equilibrium().x)
  check.raises({ "fuzz: no length" }, r.metrics, r, setmetatable({}, { __len = function() error("fuzz: no length", 0) end }))
  check.raises({ "no column named '5'" }, r.metrics, r, { "e_x", 5 })
  check.ok(r:metrics({ "e_x", "e_z" }).e_z.PE ~= nil, "run:metrics by name")
end

-- 6. the randomized fuzzer (tests/fuzz/api.lua), in a scratch working
-- directory with a time limit (300 s: slow sanitizer builds); NS_FUZZ_SEED / NS_FUZZ_CALLS pass through
local exe = os.getenv "NANOSTAGE_EXE"
if exe then
  local dir = check.tmpdir "api_fuzz"
  local fuzzer = arg[0]:gsub("/lua/[^/]*$", "/fuzz/api.lua") -- beside this file in the source tree
  local out, code = check.sh(("cd %s && %s --timeout 300 run %s"):format(check.q(dir), check.q(exe), check.q(fuzzer)))
  io.write(out)
  check.eq(code, 0, "the API fuzzer ended cleanly (the seed is above)")
else
  print "test_api_fuzz: NANOSTAGE_EXE not set, the fuzzer skipped"
end

check.done "test_api_fuzz"
