-- The GUI's forms, generated from the template schemas (gui-spec/README.md):
-- one JSON Schema 2020-12 document per template, each parameter with its
-- unit, default, range and documentation, each nested table a group. `nanostage
-- gui-spec` writes them to gui-spec/forms/; tests/gui/test_forms.lua fails
-- when the committed files differ from what the schemas give (drift check).
local api = require "nanostage.api"
local json = require "nanostage.json"
local library = require "nanostage.library"
local schema = require "nanostage.schema"
local template = require "nanostage.template"

local M = {}

-- a default or example as the YAML writes it: "5 mm", 0.015, "[1 kg.m2, 2 kg.m2]"
local function yaml_text(v)
  if type(v) == "table" then
    local parts = {}
    for i, x in ipairs(v) do parts[i] = yaml_text(x) end
    return "[" .. table.concat(parts, ", ") .. "]"
  end
  return tostring(v)
end

local function sorted_keys(t)
  local keys = {}
  for k in pairs(t) do keys[#keys + 1] = k end
  table.sort(keys)
  return keys
end

-- the JSON Schema of one schema entry (path: its dotted parameter path)
local function field(entry, path)
  local t = entry[1]
  local out = { description = entry.doc, ["x-path"] = path }
  if t == "table" then
    out.type, out.properties, out["x-group"] = "object", {}, path
    for _, k in ipairs(sorted_keys(entry.fields or {})) do
      out.properties[k] = field(entry.fields[k], path .. "." .. k)
    end
    local req = {}
    for _, k in ipairs(sorted_keys(entry.fields or {})) do if entry.fields[k].required then req[#req + 1] = k end end
    if #req > 0 then out.required = req end
    return out
  end
  -- every leaf is text as the YAML reads it ("5 mm", "0.5", "[1, 2]", a name)
  out.type = "string"
  out["x-type"] = t
  if entry.default ~= nil then out.default = yaml_text(entry.default) end
  local unit = schema.unit_of(t)
  if unit then
    out["x-unit"] = unit
    out.examples = { schema.kinds[t][2] }
  end
  if t == "enum" then out.enum = entry.values end
  local kind = t:match "^ref:(.+)$"
  if kind then out["x-ref"] = kind end
  if entry.range then
    out["x-range"] = { lo = entry.range[1] or entry.range.lo, hi = entry.range[2] or entry.range.hi,
                       open = entry.open or nil }
  end
  if t == "list" then
    out["x-of"] = entry.of and entry.of[1]
    if entry.of and entry.of[1] == "table" then out.readOnly = true end -- edited in the YAML only
    out["x-n"] = entry.n
  end
  return out
end

-- guispec.form(name) -> the JSON Schema (a Lua table) of template name
function M.form(name)
  api.arg("guispec.form", 1, "name", name, "string")
  local t = template.load(name)
  local doc = { ["$schema"] = "https://json-schema.org/draft/2020-12/schema",
                ["$id"] = "nanostage:gui-spec/forms/" .. name .. ".json",
                title = name, description = t.doc, type = "object", properties = {},
                ["x-template-file"] = t.file:match "(templates/.*)$" or t.file }
  for _, k in ipairs(sorted_keys(t.params or {})) do doc.properties[k] = field(t.params[k], k) end
  local req = {}
  for _, k in ipairs(sorted_keys(t.params or {})) do if t.params[k].required then req[#req + 1] = k end end
  if #req > 0 then doc.required = req end
  return doc
end

-- guispec.text(name) -> the file content of a form (canonical JSON)
function M.text(name)
  api.arg("guispec.text", 1, "name", name, "string")
  return json.encode(M.form(name), true) .. "\n"
end

-- guispec.write([dir]) -> the files written: every template's form in dir
-- (default <root>/gui-spec/forms)
function M.write(dir)
  api.arg("guispec.write", 1, "dir", dir, "string", true)
  local core = require "nanostage.core"
  dir = dir or (library.root() .. "/gui-spec/forms")
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  local files = {}
  for _, name in ipairs(template.list()) do
    local f = dir .. "/" .. name .. ".json"
    ok, err = core.fs_write_atomic(f, M.text(name))
    if not ok then error(err, 0) end
    files[#files + 1] = f
  end
  return files
end

return M
