-- gui-spec/: the committed forms are what the template schemas generate
-- (drift check: `nanostage gui-spec` regenerates them), every parameter of
-- `describe` is a field of its form, and every screen file is well-formed.
local core = require "nanostage.core"
local json = require "nanostage.json"
local schema = require "nanostage.schema"
local template = require "nanostage.template"
local guispec = require "nanostage.guispec"
local check = require "check"

local root = require("nanostage.library").root() .. "/gui-spec"

local function read(path)
  local f = assert(io.open(path, "rb"))
  local s = f:read "a"
  f:close()
  return s
end

-- every path of a form, leaves and groups
local function paths(node, out)
  for _, p in pairs(node.properties or {}) do
    out[p["x-path"]] = p
    paths(p, out)
  end
  return out
end

local names = template.list()
local committed = {}
for _, n in ipairs(core.fs_list(root .. "/forms")) do committed[n] = true end
for _, name in ipairs(names) do
  local file = root .. "/forms/" .. name .. ".json"
  check.ok(core.fs_exists(file), file .. " exists (run `nanostage gui-spec`)")
  check.eq(read(file), guispec.text(name), file .. " is what the schema generates (run `nanostage gui-spec`)")
  committed[name .. ".json"] = nil
  local form = paths(json.decode(read(file)), {})
  local t = template.load(name)
  for _, row in ipairs(schema.describe(t.params)) do
    if not row.path:find("[]", 1, true) then
      local f = form[row.path]
      check.ok(f, name .. ": parameter " .. row.path .. " has a field")
      if f and row.unit then check.eq(f["x-unit"], row.unit, name .. ": unit of " .. row.path) end
      if f and row.type == "table" then check.eq(f["x-group"], row.path, name .. ": group " .. row.path) end
    end
  end
end
check.eq(next(committed), nil, "gui-spec/forms has no form of a template that does not exist")

-- a form of a known schema, field by field
local f = guispec.form "htype"
check.eq(f["$schema"], "https://json-schema.org/draft/2020-12/schema", "JSON Schema 2020-12")
local dz = f.properties.drive.properties.x.properties.dz
check.eq(dz.type, "string", "quantities are text as the YAML writes them")
check.eq(dz["x-unit"], "m", "drive.x.dz unit")
check.eq(dz.default, "0 mm", "drive.x.dz default")
check.eq(dz.examples[1], "5 mm", "drive.x.dz example")
check.eq(f.properties.drive.properties.x.properties.motor["x-ref"], "motor", "a ref field names its kind")
check.eq(f.properties.base.properties.mount.enum[1], "clamped", "an enum field lists its values")

-- the screens: one file each, with an id, a title, an order and panels with a type
local seen = {}
for _, n in ipairs(core.fs_list(root .. "/screens")) do
  local s = json.decode(read(root .. "/screens/" .. n))
  check.ok(type(s) == "table" and type(s.id) == "string" and n == s.id .. ".json", n .. ": id matches the file name")
  check.ok(type(s.title) == "string" and type(s.order) == "number", n .. ": title and order")
  check.ok(type(s.panels) == "table" and #s.panels > 0, n .. ": panels")
  for i, p in ipairs(s.panels) do check.ok(type(p.type) == "string" and type(p.title) == "string", ("%s: panel %d type and title"):format(n, i)) end
  seen[s.id] = true
end
for _, id in ipairs { "library", "editor", "run", "compare", "bearing", "modes", "studies" } do
  check.ok(seen[id], "screen " .. id)
end
check.done "test_gui_spec"
