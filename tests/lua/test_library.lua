-- Tests of nanostage.library: search path, overrides, base inheritance, validation and check.
local core = require "nanostage.core"
local library = require "nanostage.library"

local checks, bad_cases = 0, 0
local function fail(msg) error(msg, 2) end
local function eq(got, want, what)
  checks = checks + 1
  if got ~= want then fail(("%s: expected %s, got %s"):format(what, tostring(want), tostring(got))) end
end
local function near(got, want, what)
  checks = checks + 1
  if type(got) ~= "number" or math.abs(got - want) > 1e-12 * math.abs(want) then
    fail(("%s: expected %.17g, got %s"):format(what, want, tostring(got)))
  end
end
local function contains(s, subs, what)
  for _, sub in ipairs(subs) do
    if not s:find(sub, 1, true) then fail(("%s: %q lacks %q"):format(what, s, sub)) end
  end
end
-- fn() must raise an error whose message contains every substring
local function raises(what, fn, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  local ok, err = pcall(fn)
  if ok then fail(what .. ": expected an error") end
  contains(tostring(err), { ... }, what)
  return err
end
local function has_problem(problems, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  for _, p in ipairs(problems) do
    local all = true
    for _, s in ipairs { ... } do if not p:find(s, 1, true) then all = false end end
    if all then return p end
  end
  fail(("no problem contains %q; problems:\n%s"):format(table.concat({ ... }, "' and '"), table.concat(problems, "\n")))
end

-- the kinds used here
library.register_kind("bearing", {
  stiffness = { "stiffness", required = true },
  gap = { "length", default = "8 um" },
  supply = { "pressure", default = "5 bar" },
  orifice = { "table", fields = { diameter = { "length", default = "0.1 mm" }, count = { "integer", default = 1 } } },
})
library.register_kind("motor", { peak_force = { "force", required = true } })
library.register_kind("stage", function(raw)
  if raw.template == "single_axis" then
    return { template = { "string" }, carriage_mass = { "mass", required = true }, pad = { "ref:bearing", required = true } }
  end
  return nil, ("unknown template '%s' (did you mean 'single_axis'?)"):format(tostring(raw.template)), "template"
end)

-- search path: the bundled library first, then NANOSTAGE_PATH, then add_path
library.reset()
library.getenv = function(k) if k == "NANOSTAGE_PATH" then return "fixtures/lib_x:fixtures/lib_y" end return os.getenv(k) end
library.add_path "fixtures/lib_a"
local sp = library.search_path()
eq(sp[1]:match "/library$", "/library", "bundled library first")
eq(sp[2], "fixtures/lib_x", "NANOSTAGE_PATH entries next")
eq(sp[3], "fixtures/lib_y", "NANOSTAGE_PATH order")
eq(sp[4], "fixtures/lib_a", "add_path last")
library.getenv = os.getenv
raises("add_path of a missing directory", function() library.add_path "fixtures/nope" end,
       "library.add_path: 'fixtures/nope' is not a directory")

-- from here on, only the fixtures
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
local idx = library.index()
eq(idx.bearing.tfx_pad_40mm.file, "fixtures/lib_a/bearings/tfx_pad_40mm.yaml", "index entry")
eq(#library.problems(), 0, "lib_a has no problems")

-- load: validated, SI, base merged deeply
local b = library.load("bearing", "tfx_pad_40mm_6bar")
near(b.supply, 6e5, "override in the derived component")
near(b.stiffness, 3.1e7, "stiffness in N/m")
near(b.gap, 8e-6, "inherited from base")
near(b.orifice.diameter, 1e-4, "deep merge keeps the base's nested keys")
eq(b.orifice.count, 2, "deep merge overrides a nested key")
eq(b.name, "tfx_pad_40mm_6bar", "name not inherited")
eq(b.source, nil, "source not inherited")
eq(b.base, "tfx_pad_40mm", "base kept")
local raw, where = library.get("bearing", "tfx_pad_40mm_6bar")
eq(raw.supply, "6 bar", "get returns the raw table")
eq(where(raw, "supply"), "fixtures/lib_a/bearings/tfx_pad_40mm_6bar.yaml:5:9", "where: own key")
eq(where(raw, "gap"), "fixtures/lib_a/bearings/tfx_pad_40mm.yaml:6:6", "where: inherited key")
eq(where(raw.orifice, "diameter"), "fixtures/lib_a/bearings/tfx_pad_40mm.yaml:9:13", "where: inherited nested key")
eq(where(raw.orifice, "count"), "fixtures/lib_a/bearings/tfx_pad_40mm_6bar.yaml:8:10", "where: overridden nested key")
local s = library.load("stage", "tfx_stage")
near(s.carriage_mass, 8, "stage via a template-dependent schema")
eq(s.pad, "tfx_pad_40mm_6bar", "reference resolved")

-- a later directory overrides an earlier one, and may extend it with base: <its own name>
library.add_path "fixtures/lib_b"
local o = library.index().bearing.tfx_pad_40mm
eq(o.file, "fixtures/lib_b/bearings/tfx_pad_40mm.yaml", "override recorded")
eq(o.overrides.file, "fixtures/lib_a/bearings/tfx_pad_40mm.yaml", "overridden entry kept")
b = library.load("bearing", "tfx_pad_40mm")
near(b.gap, 6e-6, "overriding value")
near(b.stiffness, 2.46e7, "extended from the overridden component")
b = library.load("bearing", "tfx_pad_40mm_6bar")
near(b.gap, 6e-6, "a derived component sees the override")

-- unknown names: did you mean, and the directories searched
raises("unknown name", function() library.get("bearing", "tfx_pad_40m") end,
       "unknown bearing 'tfx_pad_40m' (did you mean 'tfx_pad_40mm'?); searched: fixtures/lib_a, fixtures/lib_b")
raises("unknown kind", function() library.load("isolator", "tfx_iso") end,
       "unknown isolator 'tfx_iso' (no isolator in the library)")

-- duplicates in one tree, cycles
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_dup"
has_problem(library.problems(), "fixtures/lib_dup/y/p.yml:2:7: duplicate bearing 'tfx_dup': also defined in fixtures/lib_dup/x/p.yaml:2:7")
raises("duplicate", function() library.get("bearing", "tfx_dup") end, "duplicate bearing 'tfx_dup'", "lib_dup/x/p.yaml", "lib_dup/y/p.yml")
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_cycle"
raises("cycle", function() library.load("bearing", "tfx_a") end,
       "fixtures/lib_cycle/c.yaml:3:7: base: cyclic base chain tfx_a -> tfx_b -> tfx_c -> tfx_a")

-- load of an invalid component: all problems, one per line, with positions
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
library.add_path "fixtures/lib_bad"
local err = raises("invalid component", function() library.load("bearing", "tfx_bad_values") end,
                   "fixtures/lib_bad/bad_values.yaml:3:1: unknown key 'stifness' (did you mean 'stiffness'?)")
local lines = {}
for l in err:gmatch "[^\n]+" do lines[#lines + 1] = l end
eq(#lines, 5, "one problem per line:\n" .. err)
contains(err, { "bad_values.yaml:1:1: missing required key 'stiffness'",
                "bad_values.yaml:4:6: gap: expected a length (e.g. '5 mm'), found '8 mmm': unknown unit 'mmm' in '8 mmm'",
                "bad_values.yaml:5:9: supply: expected a pressure", "'kg' is a mass",
                "bad_values.yaml:7:3: orifice: unknown key 'diamter' (did you mean 'diameter'?)" }, "load problems")
raises("bad reference", function() library.load("stage", "tfx_bad_ref") end,
       "bad_ref.yaml:5:6: pad: unknown bearing 'tfx_pad_40m' (did you mean 'tfx_pad_40mm'?)")
raises("bad template", function() library.load("stage", "tfx_bad_template") end,
       "bad_template.yaml:3:11: template: unknown template 'doubel_axis' (did you mean 'single_axis'?)")
raises("missing base", function() library.load("bearing", "tfx_missing_base") end,
       "missing_base.yaml:3:7: base: unknown bearing 'tfx_nope'")
local probs = library.problems()
has_problem(probs, "fixtures/lib_bad/syntax.yaml:3:1:", "did not find expected ',' or ']'")
has_problem(probs, "fixtures/lib_bad/no_name.yaml:1:1: missing required key 'name'")
has_problem(probs, "fixtures/lib_bad/a_list.yaml:1:1: expected a mapping with 'kind' and 'name'")

-- check: every file under the paths
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
local ps = library.check "fixtures/lib_a"
eq(#ps, 0, "check of a good tree: " .. table.concat(ps, "\n"))
ps = library.check { "fixtures/lib_bad", "fixtures/lib_cycle/a.yaml", "fixtures/lib_cycle/b.yaml", "fixtures/lib_cycle/c.yaml", "fixtures/nothing.yaml" }
has_problem(ps, "fixtures/lib_bad/unknown_kind.yaml:1:7: kind: unknown kind 'bearng' (did you mean 'bearing'?)")
has_problem(ps, "bad_values.yaml:3:1: unknown key 'stifness'")
has_problem(ps, "bad_values.yaml:4:6: gap:")
has_problem(ps, "bad_ref.yaml:5:6: pad: unknown bearing 'tfx_pad_40m'")
has_problem(ps, "bad_template.yaml:3:11: template: unknown template")
has_problem(ps, "missing_base.yaml:3:7: base: unknown bearing 'tfx_nope'")
has_problem(ps, "syntax.yaml:3:1:")
has_problem(ps, "no_name.yaml:1:1: missing required key 'name'")
has_problem(ps, "cyclic base chain")
has_problem(ps, "fixtures/nothing.yaml: no such file or directory")
for _, p in ipairs(ps) do
  checks = checks + 1
  if p:find("\n", 1, true) then fail("problem is not one line: " .. p) end
end

-- a component generated on the fly, in a fresh directory
local dir = os.tmpname()
os.remove(dir)
assert(core.fs_mkdir_p(dir))
assert(core.fs_write_atomic(dir .. "/m.yaml", "kind: motor\nname: tfx_tmp_motor\npeak_force: 0.3 kN\n"))
library.add_path(dir)
near(library.load("motor", "tfx_tmp_motor").peak_force, 300, "component from a new directory")
assert(core.fs_remove(dir .. "/m.yaml"))
assert(core.fs_remove(dir))
eq(core.fs_exists(dir), false, "temporary directory removed")

-- wrong arguments
raises("load without kind", function() library.load() end, "kind must be a string")
raises("register_kind without schema", function() library.register_kind("x") end, "expected a schema function or table")

print(("test_library: %d checks, %d bad-input cases, ok"):format(checks, bad_cases))
