-- Model templates: Lua modules under templates/ (and a user's own template
-- directories), each with a schema; component templates also give the schema
-- of their library kind (bearing, isolator, motor, trajectory, ...).
local components = require "nanostage.components"
local core = require "nanostage.core"
local library = require "nanostage.library"

local M = {}

local loaded = {}   -- name -> template
local level = {}    -- name -> index in search_path() of the directory it was loaded from
local extra = {}    -- directories added with add_path

-- template directories in priority order: bundled, then each NANOSTAGE_PATH
-- entry's templates/ folder, then add_path directories (later wins)
function M.search_path()
  local dirs = { library.root() .. "/templates" }
  local env = os.getenv "NANOSTAGE_PATH"
  if env then
    for d in env:gmatch "[^:]+" do dirs[#dirs + 1] = d .. "/templates" end
  end
  for _, d in ipairs(extra) do dirs[#dirs + 1] = d end
  return dirs
end

function M.add_path(dir)
  extra[#extra + 1] = dir
  loaded, level = {}, {}
  components.reset()
end

-- The sandbox a template runs in (docs/USER_TEMPLATES.md): built from a
-- whitelist, so a template reaches nothing that touches files, processes or
-- state shared with the host or other templates.
--   * the standard library without io, os, debug, package, load, loadfile,
--     dofile, require, collectgarbage, rawset, coroutine, string.dump and
--     math.randomseed; string, math, table and utf8 are the template's own
--     copies;
--   * getmetatable sees only metatables the template set itself (not the
--     string metatable, not the host's), setmetatable refuses __gc (no
--     template code runs after its evaluation) and foreign metatables;
--   * require gives only the modules of REQUIRE (read-only views) and other
--     templates (nanostage.templates.<name>, also read-only views);
--   * the chunk and every function of the template table run under a cap of
--     MEMORY_CAP bytes of Lua memory (core.sandbox_call); their arguments
--     and results cross as plain data copied inside the cap (plain), so no
--     metamethod of the template runs later, outside it, on a table the
--     host holds;
--   * a grid map's `file` must be a name a library file gave (schema type
--     "file"), never one the template made up (M.check_files).
M.MEMORY_CAP = 256 * 1024 * 1024

local REQUIRE = {
  ["nanostage.builder"] = function() return require "nanostage.builder" end,
  ["nanostage.core.units"] = function() return require("nanostage.core").parts.units end,
  ["nanostage.core.laws"] = function() return require("nanostage.core").parts.laws end,
  ["nanostage.core.metrics"] = function() return require("nanostage.core").parts.metrics end,
}

local function allowed_list()
  local names = {}
  for k in pairs(REQUIRE) do names[#names + 1] = k end
  table.sort(names)
  return table.concat(names, ", ") .. ", nanostage.templates.<name>"
end

-- a read-only view of module t (its fields read through, writes refused)
local function readonly(t, name)
  return setmetatable({}, {
    __index = t,
    __newindex = function(_, k) error(("module '%s' is read-only (field '%s')"):format(name, tostring(k)), 2) end,
    __pairs = function() return next, t, nil end,
    __len = function() return #t end,
    __metatable = false,
  })
end

local function copy(lib, drop)
  local t = {}
  for k, v in pairs(lib) do if not (drop and drop[k]) then t[k] = v end end
  return t
end

local function sandbox()
  local env = {}
  for _, k in ipairs { "assert", "error", "ipairs", "next", "pairs", "pcall", "select", "tonumber",
                       "tostring", "type", "xpcall", "rawget", "rawequal", "rawlen" } do
    env[k] = _G[k]
  end
  env.string = copy(string, { dump = true })
  env.math = copy(math, { randomseed = true })
  env.table, env.utf8 = copy(table), copy(utf8)
  local own = setmetatable({}, { __mode = "k" }) -- the metatables this template set
  env.getmetatable = function(v)
    local mt = getmetatable(v)
    if mt == nil or own[mt] then return mt end
    error("getmetatable: a template sees only the metatables it set itself", 2)
  end
  env.setmetatable = function(t, mt)
    if type(t) ~= "table" then error("setmetatable: bad argument #1 (table expected)", 2) end
    local old = getmetatable(t)
    if old ~= nil and not own[old] then
      error("setmetatable: a template may replace only the metatables it set itself", 2)
    end
    if mt ~= nil then
      if type(mt) ~= "table" then error("setmetatable: bad argument #2 (nil or table expected)", 2) end
      if rawget(mt, "__gc") ~= nil then error("setmetatable: templates may not set __gc", 2) end
      own[mt] = true
    end
    return setmetatable(t, mt)
  end
  local views = {}
  env.require = function(name)
    if type(name) ~= "string" then
      error(("require: expected a module name, got %s"):format(type(name)), 2)
    end
    if not views[name] then
      local t = name:match "^nanostage%.templates%.(.+)$"
      if t then views[name] = readonly(M.load(t), name)
      elseif REQUIRE[name] then views[name] = readonly(REQUIRE[name](), name)
      else
        error(("templates may require only %s, not '%s'"):format(allowed_list(), name:sub(1, 80)), 2)
      end
    end
    return views[name]
  end
  return env
end

-- plain(file, v, seen) -> v as plain data, read raw (no metamethod runs):
-- tables copied without their metatables (shared parts and cycles kept),
-- functions wrapped to run under the cap again (capped); run inside the cap
local capped
local function plain(file, v, seen)
  local tv = type(v)
  if tv == "function" then return capped(file, v) end
  if tv ~= "table" then return v end
  if seen[v] then return seen[v] end
  local out = {}
  seen[v] = out
  for k, x in next, v do out[plain(file, k, seen)] = plain(file, x, seen) end
  return out
end

local function plain_all(file, ...)
  local n, r, seen = select("#", ...), { ... }, {}
  for i = 1, n do r[i] = plain(file, r[i], seen) end
  return table.unpack(r, 1, n)
end

-- capped(file, f) -> a function running f under the cap on plain copies of
-- its arguments, its results plain
function capped(file, f)
  local function run(...) return plain_all(file, f(plain_all(file, ...))) end
  return function(...) return core.sandbox_call(M.MEMORY_CAP, file, run, ...) end
end

-- a template name is a name, not a path: letters, digits, '_' and '-',
-- optionally qualified by its category folder (category/name)
local NAME = "[%w_][%w_%-]*"
local function check_name(name)
  if type(name) ~= "string" then error("template name must be a string", 3) end
  if not (name:match("^" .. NAME .. "$") or name:match("^" .. NAME .. "/" .. NAME .. "$")) or #name > 128 then
    error(("'%s' is not a template name (letters, digits, '_' and '-', or category/name; no '/' otherwise, no '\\' or '..': "
           .. "templates are found only on the template search path)"):format(name:sub(1, 80)), 0)
  end
end

-- the file defining template `name` (<dir>/<category>/<name>.lua) and its
-- directory's index in the search path, or nil, dirs. A later directory
-- overrides an earlier one's template of the same category and name; a name
-- in two categories is an error naming both files (names are unique across
-- categories, or qualified: category/name).
local function find(name)
  local want, base = name:match "^(.-)/(.+)$"
  base = base or name
  local dirs = M.search_path()
  local hits = {}
  for i = #dirs, 1, -1 do
    for _, cat in ipairs(core.fs_list(dirs[i]) or {}) do
      local f = dirs[i] .. "/" .. cat .. "/" .. base .. ".lua"
      if (not want or cat == want) and core.fs_exists(f) then hits[#hits + 1] = { file = f, cat = cat, level = i } end
    end
  end
  if #hits == 0 then return nil, dirs end
  for k = 2, #hits do
    if hits[k].cat ~= hits[1].cat then
      error(("template name '%s' is in two categories: %s and %s (template names are unique across categories: "
             .. "rename one, or name it with its category, '%s/%s')"):format(base, hits[1].file, hits[k].file,
             hits[1].cat, base), 0)
    end
  end
  return hits[1].file, hits[1].level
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
  check_name(name)
  if loaded[name] then return loaded[name] end
  local file, at = find(name)
  if not file then
    error(("unknown template '%s'; searched: %s"):format(name, table.concat(at, ", ")), 0)
  end
  local chunk, err = loadfile(file, "t", sandbox())
  if not chunk then error(err, 0) end
  local ok, t = pcall(capped(file, chunk)) -- each of its functions runs under the cap too
  if not ok then error(tostring(t), 0) end
  check_template(t, file)
  check_schema(t, file)
  t.file = file
  loaded[name], level[name] = t, at
  return t
end

-- template.check_files(desc, name): desc (a description template name
-- built, plain data) reads only data files a library file named (a grid
-- map's `file`, schema type "file"); raises naming the template and the file
-- otherwise: a template cannot make the host read a file of its choosing
function M.check_files(desc, name)
  local schema = require "nanostage.schema"
  local seen = {}
  local function walk(t)
    if seen[t] then return end
    seen[t] = true
    if t.kind == "grid" and t.file ~= nil and not (type(t.file) == "string" and schema.named_file(t.file)) then
      error(("template '%s': the grid map file '%s' was not named by a library file (a template may not "
             .. "choose files to read; give it as a 'file' parameter in the YAML)"):format(name,
             require("nanostage.api").excerpt(t.file)), 0)
    end
    for _, v in next, t do if type(v) == "table" then walk(v) end end
  end
  if type(desc) == "table" then walk(desc) end
end

-- every template name found, sorted
function M.list()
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

-- the topology templates (those without a `component` kind), sorted
function M.topologies()
  local out = {}
  for _, n in ipairs(M.list()) do
    local ok, t = pcall(M.load, n)
    if ok and not t.component then out[#out + 1] = n end
  end
  return out
end

-- the component templates by kind (nanostage.components): {kind = {template
-- = t} | {files = {a, b}}}; of the templates declaring a kind, the one of the
-- highest-priority directory; two of one directory clash
local function component_templates()
  local by = {}
  for _, n in ipairs(M.list()) do
    local ok, t = pcall(M.load, n)
    if ok and t.component then
      local e, lv = by[t.component], level[n]
      if not e or lv > e.level then by[t.component] = { template = t, level = lv }
      elseif lv == e.level and not e.files then e.files, e.template = { e.template.file, t.file }, nil end
    end
  end
  return by
end
components.provider = component_templates

-- registers the library kinds: a component kind's schema is its template's
-- (nanostage.components); a stage's schema is its topology template's; the
-- tolerances of a Monte Carlo are nanostage.tolerances'
function M.register_kinds()
  require("nanostage.tolerances").register()
  for kind in pairs(component_templates()) do
    local ok, t = pcall(components.template, kind)
    if ok then library.register_kind(kind, t.params, t.check)
    else library.register_kind(kind, function() return nil, tostring(t) end) end
  end
  library.register_kind("stage", function(raw)
    if type(raw.template) ~= "string" then return nil, "expected the name of a topology template", "template" end
    local ok, t = pcall(M.load, raw.template)
    if not ok then return nil, tostring(t), "template" end
    if t.component then
      return nil, ("'%s' is a %s template; a stage needs a topology template (%s)"):format(raw.template,
        t.component, table.concat(M.topologies(), ", ")), "template"
    end
    return { template = { "string", required = true, doc = "topology template" },
             params = { "table", fields = t.params, default = {}, doc = "template parameters" } }
  end)
end
library.kinds_provider = M.register_kinds

return M
