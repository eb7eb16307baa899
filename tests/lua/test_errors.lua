-- One error object from the kernel up (nanostage.errors, docs/API.md
-- "Errors"): code, kind, what, t, msg, __tostring; the kernel's failures
-- reach a script, and a sweep's failed cases come back as data with it, also
-- across a worker process.
local ns = require "nanostage"
local errors = require "nanostage.errors"
local run = require "nanostage.run"
local sweep = require "nanostage.sweep"
local check = require "check"
local core = ns.core

-- the object
local e = errors.new { kind = "touch-down", code = -3, what = "pad_1", t = 0.25, msg = "pad 'pad_1' touched down" }
check.ok(errors.is(e), "an error object")
check.eq(tostring(e), "pad 'pad_1' touched down", "tostring is the message")
check.eq(("%s"):format(e), "pad 'pad_1' touched down", "%s formats the message")
check.ok(e.kind == "touch-down" and e.code == -3 and e.what == "pad_1" and e.t == 0.25, "its fields")
check.eq(errors.new({ kind = "io", msg = "x", t = 0 / 0 }).t, nil, "NaN time: none")
check.raises({ "kind must be one of input, solver, touch-down, divergence, io, cancelled" }, errors.new,
             { kind = "oops", msg = "x" })
check.raises({ "msg must be a string" }, errors.new, { kind = "io" })
local s = errors.of "plain message"
check.ok(errors.is(s) and s.kind == "input" and s.msg == "plain message" and s.code == 0 and s.what == "",
         "a plain message becomes an input error")
check.eq(errors.of(e), e, "an object stays itself")
local ok, got = pcall(errors.raise, { kind = "io", what = "a.csv", msg = "a.csv: no such file" })
check.ok(not ok and errors.is(got) and got.what == "a.csv", "raise: the object, no position prefix")

-- the kernel's failures: a 1 t puck on a pad that cannot carry it (a bushing
-- without z stiffness holds the other five DOFs) touches down, released from
-- its initial gap in a run, and in the static equilibrium
local heavy = core.model {
  bodies = { { name = "puck", mass = 1e3, inertia = { 1, 1, 1 }, r0 = { 0, 0, 10e-6 } } },
  markers = { { name = "F", body = "puck" }, { name = "B", body = "puck" }, { name = "G", body = "ground" } },
  surfaces = { { name = "floor", body = "ground", o = { 0, 0, 0 }, u = { 1, 0, 0 }, n = { 0, 0, 1 } } },
  elements = { { kind = "gravity", name = "g", body = "puck" },
               { kind = "bushing", name = "guide", marker_a = "G", marker_b = "B", K = { 1e6, 1e6, 0, 1e3, 1e3, 1e3 } },
               { kind = "pad", name = "pad_1", marker = "F", surface = "floor", h0 = 10e-6,
                 load = { kind = "linear", f0 = 0, k0 = 1e6, hr = 10e-6 } } },
  trajectory = { segments = { { kind = "dwell", duration = 0.01 } } },
  operating_point = "F",
}
local x0 = {}
for i = 1, 12 do x0[i] = 0 end
local r = heavy:simulate(x0)
local okr, msg, kind, code, what, t = r:ok()
check.ok(not okr and kind == "touch-down" and code == -3 and what == "pad_1" and t > 0 and t < 5e-3,
         ("run:ok(): %s, %s, %s, %s, %s"):format(tostring(msg), tostring(kind), tostring(code), tostring(what), tostring(t)))
local k = errors.kernel("stage 'puck': ", msg, kind, code, what, t)
check.ok(k.msg == "stage 'puck': " .. msg and k.kind == "touch-down" and k.t == t, "errors.kernel")
local okh, err = pcall(run.from_model, heavy, "heavy", nil)
check.ok(not okh and errors.is(err), "run.from_model raises an error object: " .. tostring(err))
check.ok(err.kind == "touch-down" and err.code == -3 and err.what == "pad_1" and err.msg:find("^stage 'heavy': "),
         ("the equilibrium's touch-down: %s / %s / %s"):format(err.kind, err.what, err.msg))

-- a sweep's failed cases as data, with the object, in process and across a worker
local stage = ns.stage "single_axis_reference"
local cases = {
  { label = "fine", set = {}, values = { variant = "fine" } },
  -- (distinct models: identical cases would run once)
  { label = "bad value", set = { { "solver.rtol", 1.1e-6 } }, values = { variant = "bad value" } },
  { label = "diverges", set = { { "solver.rtol", 1.2e-6 } }, values = { variant = "diverges" } },
}
local function prepare(_, c)
  if c.label == "bad value" then error("prepare: no option 'speed' in this case", 0) end
  if c.label == "diverges" then
    errors.raise { kind = "divergence", code = -5, what = "carriage", t = 0.125, msg = "body 'carriage' diverged" }
  end
end
for _, workers in ipairs { 0, 1 } do
  local dir = check.tmpdir("errors_sweep" .. workers)
  local res = sweep.run(stage, cases, { dir = dir, workers = workers, tolerate = true, prepare = prepare, tag = "errors" })
  local at = ("workers = %d: "):format(workers)
  check.eq(#res.cases, 1, at .. "one case ran")
  check.eq(res.cases[1].label, "fine", at .. "the case that ran")
  check.eq(#res.failed, 2, at .. "two failed")
  local f1, f2 = res.failed[1], res.failed[2]
  check.ok(f1.label == "bad value" and f1.index == 2 and errors.is(f1.error) and f1.error.kind == "input"
           and f1.message == "prepare: no option 'speed' in this case", at .. "a plain error: an input error: "
           .. tostring(f1.message))
  check.ok(f2.label == "diverges" and f2.index == 3 and f2.error.kind == "divergence" and f2.error.code == -5
           and f2.error.what == "carriage" and f2.error.t == 0.125 and f2.message == "body 'carriage' diverged",
           at .. "the divergence keeps every field")
  check.ok(core.fs_exists(res.csv), at .. "the CSV of the finished cases is written")
  -- without tolerate: one error object carrying the same list
  local okn, en = pcall(sweep.run, stage, cases, { dir = dir, workers = workers, prepare = prepare, tag = "errors" })
  check.ok(not okn and errors.is(en) and #en.failed == 2 and en.failed[2].error.kind == "divergence",
           at .. "raised with the failed list: " .. tostring(en))
  check.contains(en.msg, { "sweep: 2 of 3 cases failed", "  diverges: body 'carriage' diverged" }, at .. "its message")
end

check.done "test_errors"
