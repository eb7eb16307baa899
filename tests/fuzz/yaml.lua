-- fuzz_yaml driver: the input as a YAML file, loaded with core.load_yaml and
-- validated against the htype template's schema (its params, or the whole
-- document when there is no params mapping). Errors must be values.
local core = require "nanostage.core"
local schema = require "nanostage.schema"
local template = require "nanostage.template"
local library = require "nanostage.library"

template.register_kinds()
local htype = template.load "htype"
local idx = library.index()
local path = ("%s/nanostage_fuzz_yaml.%s.yaml"):format(os.getenv "TMPDIR" or "/tmp", tostring(idx):match "0x(%x+)")

local function resolve(kind, name)
  if type(name) == "string" and idx[kind] and idx[kind][name] then return true end
  return nil, ("unknown %s '%s'"):format(kind, tostring(name))
end

local fuzz = dofile(NS_FUZZ_DIR .. "/messages.lua")

return function(input)
  local f = assert(io.open(path, "wb"))
  f:write(input)
  f:close()
  local doc, marks = core.load_yaml(path)
  if doc == nil then return fuzz.check_message("load_yaml", marks, input) end
  local target = doc
  if type(doc) == "table" and type(doc.params) == "table" then target = doc.params end
  local ok, v, problems = pcall(schema.validate, target, htype.params,
    { marks = marks, file = path, source = "yaml", resolve = resolve })
  if not ok then
    if tostring(v):find "not enough memory" then return end
    error("schema.validate raised: " .. tostring(v), 0)
  end
  if type(problems) ~= "table" then error("schema.validate: no problem list", 0) end
  for _, p in ipairs(problems) do fuzz.check_message("schema.validate", p, input) end
end
