-- Tests of nanostage.library: search path, overrides, base inheritance, validation and check.
local core = require "nanostage.core"
local library = require "nanostage.library"

local check = require "check"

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
check.eq(sp[1]:match "/library$", "/library", "bundled library first")
check.eq(sp[2], "fixtures/lib_x", "NANOSTAGE_PATH entries next")
check.eq(sp[3], "fixtures/lib_y", "NANOSTAGE_PATH order")
check.eq(sp[4], "fixtures/lib_a", "add_path last")
library.getenv = os.getenv
check.raises({ "library.add_path: 'fixtures/nope' is not a directory" }, function() library.add_path "fixtures/nope" end)

-- from here on, only the fixtures
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
local idx = library.index()
check.eq(idx.bearing.tfx_pad_40mm.file, "fixtures/lib_a/bearings/tfx_pad_40mm.yaml", "index entry")
check.eq(#library.problems(), 0, "lib_a has no problems")

-- load: validated, SI, base merged deeply
local b = library.load("bearing", "tfx_pad_40mm_6bar")
check.rel(b.supply, 6e5, 1e-12, "override in the derived component")
check.rel(b.stiffness, 3.1e7, 1e-12, "stiffness in N/m")
check.rel(b.gap, 8e-6, 1e-12, "inherited from base")
check.rel(b.orifice.diameter, 1e-4, 1e-12, "deep merge keeps the base's nested keys")
check.eq(b.orifice.count, 2, "deep merge overrides a nested key")
check.eq(b.name, "tfx_pad_40mm_6bar", "name not inherited")
check.eq(b.source, nil, "source not inherited")
check.eq(b.base, "tfx_pad_40mm", "base kept")
local raw, where = library.get("bearing", "tfx_pad_40mm_6bar")
check.eq(raw.supply, "6 bar", "get returns the raw table")
check.eq(where(raw, "supply"), "fixtures/lib_a/bearings/tfx_pad_40mm_6bar.yaml:5:9", "where: own key")
check.eq(where(raw, "gap"), "fixtures/lib_a/bearings/tfx_pad_40mm.yaml:6:6", "where: inherited key")
check.eq(where(raw.orifice, "diameter"), "fixtures/lib_a/bearings/tfx_pad_40mm.yaml:9:13", "where: inherited nested key")
check.eq(where(raw.orifice, "count"), "fixtures/lib_a/bearings/tfx_pad_40mm_6bar.yaml:8:10", "where: overridden nested key")
local s = library.load("stage", "tfx_stage")
check.rel(s.carriage_mass, 8, 1e-12, "stage via a template-dependent schema")
check.eq(s.pad, "tfx_pad_40mm_6bar", "reference resolved")

-- a later directory overrides an earlier one, and may extend it with base: <its own name>
library.add_path "fixtures/lib_b"
local o = library.index().bearing.tfx_pad_40mm
check.eq(o.file, "fixtures/lib_b/bearings/tfx_pad_40mm.yaml", "override recorded")
check.eq(o.overrides.file, "fixtures/lib_a/bearings/tfx_pad_40mm.yaml", "overridden entry kept")
b = library.load("bearing", "tfx_pad_40mm")
check.rel(b.gap, 6e-6, 1e-12, "overriding value")
check.rel(b.stiffness, 2.46e7, 1e-12, "extended from the overridden component")
b = library.load("bearing", "tfx_pad_40mm_6bar")
check.rel(b.gap, 6e-6, 1e-12, "a derived component sees the override")

-- unknown names: did you mean, and the directories searched
check.raises({ "unknown bearing 'tfx_pad_40m' (did you mean 'tfx_pad_40mm'?); searched: fixtures/lib_a, fixtures/lib_b" }, function() library.get("bearing", "tfx_pad_40m") end)
check.raises({ "unknown isolator 'tfx_iso' (no isolator in the library)" }, function() library.load("isolator", "tfx_iso") end)

-- duplicates in one tree, cycles
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_dup"
check.has_problem(library.problems(), { "fixtures/lib_dup/y/p.yml:2:7: duplicate bearing 'tfx_dup': also defined in fixtures/lib_dup/x/p.yaml:2:7" })
check.raises({ "duplicate bearing 'tfx_dup'", "lib_dup/x/p.yaml", "lib_dup/y/p.yml" }, function() library.get("bearing", "tfx_dup") end)
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_cycle"
check.raises({ "fixtures/lib_cycle/c.yaml:3:7: base: cyclic base chain tfx_a -> tfx_b -> tfx_c -> tfx_a" }, function() library.load("bearing", "tfx_a") end)

-- load of an invalid component: all problems, one per line, with positions
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
library.add_path "fixtures/lib_bad"
local err = check.raises({ "fixtures/lib_bad/bad_values.yaml:3:1: unknown key 'stifness' (did you mean 'stiffness'?)" }, function() library.load("bearing", "tfx_bad_values") end)
local lines = {}
for l in err:gmatch "[^\n]+" do lines[#lines + 1] = l end
check.eq(#lines, 5, "one problem per line:\n" .. err)
check.contains(err, { "bad_values.yaml:1:1: missing required key 'stiffness'",
                "bad_values.yaml:4:6: gap: expected a length (e.g. '5 mm'), found '8 mmm': unknown unit 'mmm' in '8 mmm'",
                "bad_values.yaml:5:9: supply: expected a pressure", "'kg' is a mass",
                "bad_values.yaml:7:3: orifice: unknown key 'diamter' (did you mean 'diameter'?)" }, "load problems")
check.raises({ "bad_ref.yaml:5:6: pad: unknown bearing 'tfx_pad_40m' (did you mean 'tfx_pad_40mm'?)" }, function() library.load("stage", "tfx_bad_ref") end)
check.raises({ "bad_template.yaml:3:11: template: unknown template 'doubel_axis' (did you mean 'single_axis'?)" }, function() library.load("stage", "tfx_bad_template") end)
check.raises({ "missing_base.yaml:3:7: base: unknown bearing 'tfx_nope'" }, function() library.load("bearing", "tfx_missing_base") end)
check.eq(#library.problems(), 0, "lib_bad: every file readable")

-- unreadable files: an error for every use of the library, listing each
library.add_path "fixtures/lib_broken"
local probs = library.problems()
check.has_problem(probs, { "fixtures/lib_broken/syntax.yaml:3:1:", "did not find expected ',' or ']'" })
check.has_problem(probs, { "fixtures/lib_broken/no_name.yaml:1:1: missing required key 'name'" })
check.has_problem(probs, { "fixtures/lib_broken/a_list.yaml:1:1: expected a mapping with 'kind' and 'name'" })
for _, use in ipairs { function() return library.index() end, function() return library.load("bearing", "tfx_pad_40mm") end,
                       function() return library.get("bearing", "tfx_pad_40mm") end } do
  check.raises({ "the component library cannot be used until these files are fixed or removed",
                 "lib_broken/syntax.yaml:3:1:", "lib_broken/no_name.yaml:1:1:", "lib_broken/a_list.yaml:1:1:" }, use)
end

-- check: every file under the paths
library.reset { bundled = false, env = false }
library.add_path "fixtures/lib_a"
local ps = library.check "fixtures/lib_a"
check.eq(#ps, 0, "check of a good tree: " .. table.concat(ps, "\n"))
ps = library.check { "fixtures/lib_bad", "fixtures/lib_broken", "fixtures/lib_cycle/a.yaml", "fixtures/lib_cycle/b.yaml", "fixtures/lib_cycle/c.yaml", "fixtures/nothing.yaml" }
check.has_problem(ps, { "fixtures/lib_bad/unknown_kind.yaml:1:7: kind: unknown kind 'bearng' (did you mean 'bearing'?)" })
check.has_problem(ps, { "bad_values.yaml:3:1: unknown key 'stifness'" })
check.has_problem(ps, { "bad_values.yaml:4:6: gap:" })
check.has_problem(ps, { "bad_ref.yaml:5:6: pad: unknown bearing 'tfx_pad_40m'" })
check.has_problem(ps, { "bad_template.yaml:3:11: template: unknown template" })
check.has_problem(ps, { "missing_base.yaml:3:7: base: unknown bearing 'tfx_nope'" })
check.has_problem(ps, { "syntax.yaml:3:1:" })
check.has_problem(ps, { "no_name.yaml:1:1: missing required key 'name'" })
check.has_problem(ps, { "cyclic base chain" })
check.has_problem(ps, { "fixtures/nothing.yaml: no such file or directory" })
for _, p in ipairs(ps) do check.ok(not p:find("\n", 1, true), "problem is not one line: " .. p) end

-- a component generated on the fly, in a fresh directory
local dir = os.tmpname()
os.remove(dir)
assert(core.fs_mkdir_p(dir))
assert(core.fs_write_atomic(dir .. "/m.yaml", "kind: motor\nname: tfx_tmp_motor\npeak_force: 0.3 kN\n"))
library.add_path(dir)
check.rel(library.load("motor", "tfx_tmp_motor").peak_force, 300, 1e-12, "component from a new directory")
assert(core.fs_remove(dir .. "/m.yaml"))
assert(core.fs_remove(dir))
check.eq(core.fs_exists(dir), false, "temporary directory removed")

-- wrong arguments
check.raises({ "kind must be a string" }, function() library.load() end)
check.raises({ "expected a schema function or table" }, function() library.register_kind("x") end)

check.done "test_library"
