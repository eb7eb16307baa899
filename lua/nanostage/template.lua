-- Model templates: Lua modules under templates/ (and a user's own template
-- directories), each with a schema; component templates also give the schema
-- of their library kind (bearing, isolator, motor, trajectory, ...).
local library = require "nanostage.library"

local M = {}

local loaded = {}   -- name -> template
local extra = {}    -- directories added with add_path

-- the framework's root directory
function M.root()
  local r = rawget(_G, "NANOSTAGE_ROOT")
  if type(r) == "string" and r ~= "" then return r end
  local src = debug.getinfo(1, "S").source:sub(2)
  return (src:match "^(.*)/lua/nanostage/[^/]*$") or "."
end

-- template directories in priority order: bundled, then each NANOSTAGE_PATH
-- entry's templates/ folder, then add_path directories (later wins)
function M.search_path()
  local dirs = { M.root() .. "/templates" }
  local env = os.getenv "NANOSTAGE_PATH"
  if env then
    for d in env:gmatch "[^:]+" do dirs[#dirs + 1] = d .. "/templates" end
  end
  for _, d in ipairs(extra) do dirs[#dirs + 1] = d end
  return dirs
end

function M.add_path(dir)
  extra[#extra + 1] = dir
  loaded = {}
end

-- the environment a template runs in: the safe standard library and the
-- nanostage modules, nothing that touches files or the process
local function sandbox()
  local env = {}
  for _, k in ipairs { "assert", "error", "ipairs", "next", "pairs", "pcall", "select", "tonumber",
                       "tostring", "type", "xpcall", "setmetatable", "getmetatable", "rawget", "rawequal" } do
    env[k] = _G[k]
  end
  env.math, env.string, env.table, env.utf8 = math, string, table, utf8
  env.require = function(name)
    local t = type(name) == "string" and name:match "^nanostage%.templates%.(.+)$"
    if t then return M.load(t) end
    if type(name) == "string" and name:match "^nanostage" then return require(name) end
    error("templates may only require nanostage modules, not '" .. tostring(name) .. "'", 2)
  end
  return env
end

-- path of the file defining template `name`: <dir>/<category>/<name>.lua
local function find(name)
  local core = require "nanostage.core"
  local dirs = M.search_path()
  for i = #dirs, 1, -1 do
    local cats = core.fs_list(dirs[i])
    for _, cat in ipairs(cats or {}) do
      local f = dirs[i] .. "/" .. cat .. "/" .. name .. ".lua"
      if core.fs_exists(f) then return f end
    end
  end
  return nil, dirs
end

local function check_template(t, file)
  if type(t) ~= "table" then error(file .. ": a template must return a table", 0) end
  for _, k in ipairs { "name", "doc" } do
    if type(t[k]) ~= "string" then error(("%s: template field '%s' must be a string"):format(file, k), 0) end
  end
  if type(t.params) ~= "table" then error(file .. ": template field 'params' must be a schema table", 0) end
  if t.build ~= nil and type(t.build) ~= "function" then error(file .. ": template field 'build' must be a function", 0) end
end

-- the schema of a template must be well-formed: a malformed entry is reported
-- with the template file and the line that defines the offending key
local function check_schema(t, file)
  local schema = require "nanostage.schema"
  local ok, err = pcall(schema.describe, t.params)
  if ok then ok, err = pcall(schema.validate, {}, t.params, { source = "lua" }) end
  if ok then return end
  err = tostring(err)
  local key = err:match "schema error at '([^']+)'"
  local line
  if key then
    local last = key:match "([%w_]+)$"
    local n = 0
    for text in io.lines(file) do
      n = n + 1
      if text:match("^%s*" .. last .. "%s*=") then line = n break end
    end
  end
  error(("%s:%s %s"):format(file, line and (line .. ":") or "", err), 0)
end

-- template.load(name) -> the template table (cached); raises an error naming
-- the file and line when the template does not load or is malformed
function M.load(name)
  if type(name) ~= "string" then error("template name must be a string", 2) end
  if loaded[name] then return loaded[name] end
  local file, dirs = find(name)
  if not file then
    error(("unknown template '%s'; searched: %s"):format(name, table.concat(dirs, ", ")), 0)
  end
  local chunk, err = loadfile(file, "t", sandbox())
  if not chunk then error(err, 0) end
  local ok, t = pcall(chunk)
  if not ok then error(tostring(t), 0) end
  check_template(t, file)
  check_schema(t, file)
  t.file = file
  loaded[name] = t
  return t
end

-- every template name found, sorted
function M.list()
  local core = require "nanostage.core"
  local names, seen = {}, {}
  for _, dir in ipairs(M.search_path()) do
    for _, cat in ipairs(core.fs_list(dir) or {}) do
      for _, f in ipairs(core.fs_list(dir .. "/" .. cat) or {}) do
        local n = f:match "^(.-)%.lua$"
        if n and not seen[n] then seen[n], names[#names + 1] = true, n end
      end
    end
  end
  table.sort(names)
  return names
end

-- registers the library kinds: a component template (field `component`)
-- gives its kind's schema; a stage's schema is its topology template's
function M.register_kinds()
  for _, n in ipairs(M.list()) do
    local ok, t = pcall(M.load, n)
    if ok and t.component then library.register_kind(t.component, t.params) end
  end
  library.register_kind("stage", function(raw)
    if type(raw.template) ~= "string" then return nil, "expected the name of a topology template", "template" end
    local ok, t = pcall(M.load, raw.template)
    if not ok then return nil, tostring(t), "template" end
    return { template = { "string", required = true, doc = "topology template" },
             params = { "table", fields = t.params, default = {}, doc = "template parameters" } }
  end)
end

return M
