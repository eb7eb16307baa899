-- The component registry: for each component kind (bearing, motor, isolator,
-- servo, trajectory, flatness, environment, interferometer, sensor_layout,
-- or a kind of the user's own) the template that describes it: the template
-- whose `component` field names the kind (docs/USER_TEMPLATES.md). The
-- builder asks the registry, not a template name, so a user's bearing or
-- sensor template on the search path plugs in the way the bundled ones do:
-- the template of the highest-priority directory that declares a kind wins;
-- two templates declaring one kind in the same directory are an error naming
-- both files.
--   local components = require "nanostage.components"
--   local A = components.template "bearing"       -- the bundled aerostatic.lua, unless overridden
--   print(A.file, A.load(product))
local api = require "nanostage.api"

local M = {}

-- set by nanostage.template: function() -> {kind = {template = t} | {files = {a, b}}}
M.provider = nil

local kinds = nil -- filled on first use; M.reset() after the search path changes

local function all()
  if not kinds then kinds = M.provider and M.provider() or {} end
  return kinds
end

-- components.reset(): forget the registry (the template search path changed)
function M.reset() kinds = nil end

-- components.template(kind) -> the template describing component kind;
-- raises when no template declares the kind, or two in one directory do
function M.template(kind)
  api.arg("components.template", 1, "kind", kind, "string")
  local e = all()[kind]
  if not e then
    local k = api.excerpt(kind)
    error(("no template declares the component kind '%s' (a template declares it with component = \"%s\"; "
           .. "declared: %s)"):format(k, k, table.concat(M.kinds(), ", ")), 0)
  end
  if e.files then
    error(("component kind '%s' is declared by two templates in one directory: %s and %s (keep one, or move one "
           .. "to a later template directory to override the other)"):format(kind, e.files[1], e.files[2]), 0)
  end
  return e.template
end

-- components.kinds() -> the declared kinds, sorted
function M.kinds()
  local out = {}
  for k in pairs(all()) do out[#out + 1] = k end
  table.sort(out)
  return out
end

return M
