-- `check` runs the validation the run runs (issue: check passed what the run
-- then rejected): component checks beyond one field's schema, and every
-- valid stage compiled (bodies, pads at their design gaps, sensors,
-- trajectory) without integrating. Each case is one file in a directory of
-- its own, checked by `nanostage check DIR` in a child process; the message
-- must carry the file with line and column and the key or element, and the
-- exit status is 1. Implausible values (a Richards load rising with the gap,
-- a reversed valid range, rtol 1) are refused with the value and the range.
local ns = require "nanostage"
local check = require "check"

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_check_validation: NANOSTAGE_EXE not set, skipped"
  return
end
local tmp = check.tmpdir "chk"

local BEARING = [[
kind: bearing
name: %s
source: test
model: %s
%s
]]
local RICHARDS = "richards: {a: %s, b: 5.0, c: %s, d: 1.2}"
local case = 0
local function refused(files, subs)
  case = case + 1
  local dir = ("%s/c%d"):format(tmp, case)
  assert(ns.core.fs_mkdir_p(dir))
  local first
  for name, text in pairs(files) do first = first or (dir .. "/" .. name); check.write(dir .. "/" .. name, text) end
  local out, code = check.sh(("NANOSTAGE_NO_TRACEBACK=1 %s check %s"):format(check.q(exe), check.q(dir)))
  check.ok(code == 1, ("case %d: exit status 1 expected (got %s):\n%s"):format(case, tostring(code), out))
  for _, s in ipairs(subs) do
    s = s:gsub("^@", first)
    check.ok(out:find(s, 1, true), ("case %d: output lacks %q:\n%s"):format(case, s, out))
  end
  check.bad = check.bad + 1
  return out
end

-- bearings: implausible and inconsistent load models
refused({ ["b.yaml"] = BEARING:format("neg_a", "richards", RICHARDS:format("-300 N", "-1.0")) },
  { "@:5:", "richards.a", "(0, inf) N", "-300" })
refused({ ["b.yaml"] = BEARING:format("rising", "richards", RICHARDS:format("300 N", "0.8")) },
  { "@:5:", "richards.c", "-inf, 0), found 0.8" })
refused({ ["b.yaml"] = BEARING:format("no_linear", "linear", "") }, { "@:4:", "model", "needs a 'linear' table" })
refused({ ["b.yaml"] = BEARING:format("decreasing", "table", "table: {h: [4 um, 3 um, 6 um], F: [300 N, 200 N, 100 N]}") },
  { "@:5:", "table.h.2", "increase strictly" })
refused({ ["b.yaml"] = BEARING:format("mismatch", "table", "table: {h: [3 um, 4 um, 6 um], F: [300 N, 200 N]}") },
  { "@:5:", "table.F", "2 loads for 3 gaps" })
refused({ ["b.yaml"] = BEARING:format("one_point", "table", "table: {h: [3 um], F: [300 N]}") },
  { "@:5:", "table.h", "1 points; a load table needs 2 to 64" })
refused({ ["b.yaml"] = BEARING:format("reversed", "richards", RICHARDS:format("300 N", "-1.0") .. "\nvalid: [15 um, 3 um]") },
  { "@:6:", "valid", "0 < h_lo < h_hi", "[15, 3] um" })

-- trajectories beyond the kernel's limit, moves without a length
local segs = {}
for i = 1, 65 do segs[i] = "  - {kind: dwell, duration: 0.01 s}" end
refused({ ["t.yaml"] = "kind: trajectory\nname: too_long\nsource: test\nsegments:\n" .. table.concat(segs, "\n") .. "\n" },
  { "@:5:", "segments", "65 segments; at most 64" })
refused({ ["t.yaml"] = "kind: trajectory\nname: no_dwell\nsource: test\nsegments:\n  - {kind: dwell}\n" },
  { "@:5:", "segments.1", "a dwell needs 'duration'" })

-- stages: a component template, an rtol that resolves nothing, and what only
-- the compiled model shows (inertia, a design gap outside the valid range)
local function stage(name, params) return ("kind: stage\nname: %s\nbase: htype_reference\nparams:\n%s"):format(name, params) end
refused({ ["s.yaml"] = "kind: stage\nname: comp\ntemplate: aerostatic\n" },
  { "@:3:", "template", "'aerostatic' is a bearing template; a stage needs a topology template", "htype" })
refused({ ["s.yaml"] = stage("loose", "  solver: {rtol: 1}\n") }, { "@:5:", "solver.rtol", "(0, 0.001]" })
refused({ ["s.yaml"] = stage("bad_inertia", "  slider: {inertia: [1 kg.m2, 1 kg.m2, -1 kg.m2]}\n") },
  { "@:2:", "stage 'bad_inertia'", "body 'slider'", "not positive definite" })
refused({ ["s.yaml"] = stage("narrow", "  bb_v: {bearing: narrow_valid}\n"),
          ["b.yaml"] = BEARING:format("narrow_valid", "richards", "richards: {a: 212.70 N, b: -6.723, c: -1.085, d: 5.384}\nvalid: [3 um, 4 um]") },
  { "stage 'narrow'", "outside the bearing's valid range [3, 4] um" })
check.done "test_check_validation"
