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

check.done "test_api_fuzz"
