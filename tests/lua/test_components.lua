-- The component registry (nanostage.components) and template lookup
-- (docs/USER_TEMPLATES.md): the builder finds each component kind's template
-- by kind, so a user's bearing template plugs in as the bundled one does; a
-- template name is unique across categories or qualified (category/name);
-- collisions are errors naming both files.
local ns = require "nanostage"
local components = require "nanostage.components"
local check = require "check"

-- the bundled templates of the kinds the builder uses
for kind, file in pairs { bearing = "bearing/aerostatic.lua", interferometer = "sensor/plane_mirror.lua",
                          servo = "control/servo.lua", trajectory = "generator/trajectory.lua",
                          flatness = "generator/flatness.lua", environment = "generator/environment.lua" } do
  local t = components.template(kind)
  check.ok(t.file:sub(-#file) == file, ("the %s template is the bundled %s (%s)"):format(kind, file, t.file))
end
check.raises({ "no template declares the component kind 'gearbox'", "bearing" }, components.template, "gearbox")

-- the pad loads of a stage: {element name = load description}
local function pad_loads(stage)
  local out = {}
  for _, e in ipairs(stage:description().elements) do
    if e.kind == "pad" then out[e.name] = e.load end
  end
  return out
end
local before = pad_loads(ns.stage "single_axis_reference")
local n = 0
for _, l in pairs(before) do
  check.eq(l.kind, "richards", "the reference pads use the Richards law")
  n = n + 1
end
check.ok(n > 0, "the reference stage has pads")

-- a user's bearing template in a temporary library: the bundled one with
-- twice the Richards asymptote
local lib = check.tmpdir "components"
local function write(rel, text)
  local path = lib .. "/" .. rel
  check.ok(ns.core.fs_mkdir_p(path:match "^(.*)/[^/]+$"), "directory of " .. rel)
  check.write(path, text)
end
write("templates/bearing/stiff_pad.lua", [[
local A = require "nanostage.templates.aerostatic"
local T = {}
for k, v in pairs(A) do T[k] = v end
T.name, T.doc = "stiff_pad", "The aerostatic pad with twice its Richards asymptote (a test)."
function T.load(b)
  local l = A.load(b)
  if l.kind == "richards" then l.a = 2 * l.a end
  return l
end
return T
]])
ns.add_path(lib)
check.ok(components.template("bearing").file:match "stiff_pad%.lua$", "the user's bearing template is the registry's")
local after = pad_loads(ns.stage "single_axis_reference")
for name, l in pairs(before) do
  check.rel(after[name].a, 2 * l.a, 1e-15, name .. ": the builder used the user's bearing template")
  check.eq(after[name].b, l.b, name .. ": other coefficients unchanged")
end

-- two templates declaring one kind in one directory: an error naming both files
local lib2 = check.tmpdir "components2"
for _, f in ipairs { "templates/bearing/pad_a.lua", "templates/bearing/pad_b.lua" } do
  local name = f:match "([%w_]+)%.lua$"
  check.ok(ns.core.fs_mkdir_p(lib2 .. "/templates/bearing"), "directory")
  check.write(lib2 .. "/" .. f, ([[
local A = require "nanostage.templates.aerostatic"
local T = {}
for k, v in pairs(A) do T[k] = v end
T.name, T.doc = "%s", "a copy of the aerostatic pad (a test)"
return T
]]):format(name))
end
ns.add_path(lib2)
check.raises({ "component kind 'bearing' is declared by two templates in one directory", "pad_a.lua",
               "pad_b.lua" }, components.template, "bearing")

-- a template name in two categories: an error naming both files; the
-- qualified name picks one
local lib3 = check.tmpdir "components3"
for _, cat in ipairs { "sensor", "generator" } do
  check.ok(ns.core.fs_mkdir_p(lib3 .. "/templates/" .. cat), "directory")
  check.write(lib3 .. "/templates/" .. cat .. "/twin.lua", ([[
return { name = "twin", doc = "the %s twin (a test)", params = {} }
]]):format(cat))
end
ns.add_path(lib3)
check.raises({ "template name 'twin' is in two categories", "sensor/twin.lua", "generator/twin.lua", "/twin'" },
             ns.template.load, "twin")
check.eq(ns.template.load("sensor/twin").doc, "the sensor twin (a test)", "sensor/twin")
check.eq(ns.template.load("generator/twin").doc, "the generator twin (a test)", "generator/twin")
-- a user's template of a bundled name in another category is a collision too
check.ok(ns.core.fs_mkdir_p(lib3 .. "/templates/drive"), "directory")
check.write(lib3 .. "/templates/drive/servo.lua", [[return { name = "servo", doc = "not the servo", params = {} }]])
check.raises({ "template name 'servo' is in two categories", "drive/servo.lua", "control/servo.lua" },
             ns.template.load, "servo")
check.raises({ "is not a template name" }, ns.template.load, "a/b/c")

check.done "test_components"
