-- Stage instances: a topology template with its parameters (from the library
-- or a script), set by path with units, compiled to a kernel model.
local core = require "nanostage.core"
local errors = require "nanostage.errors"
local library = require "nanostage.library"
local schema = require "nanostage.schema"
local template = require "nanostage.template"
local api = require "nanostage.api"

local M = {}
local Stage = {}
Stage.__index = Stage

local function deepcopy(v)
  if type(v) ~= "table" then return v end
  local o = {}
  for k, x in pairs(v) do o[k] = deepcopy(x) end
  return o
end

-- the context a template's build function gets
local function build_ctx()
  return {
    load = function(kind, name) return library.load(kind, name) end,
    solve3 = function(A, b)
      local x, err = core.solve(A, b)
      if not x then error("isolator balance: " .. err, 0) end
      return x
    end,
  }
end

-- a library reference of a parameter (schema.validate's resolve): known, or
-- the message naming it
local function resolve_ref(kind, name)
  local idx = library.index()
  if idx[kind] and idx[kind][name] then return true end
  return nil, ("unknown %s '%s'"):format(kind, tostring(name))
end

-- ns.stage(name | {template = ..., params = {...}}) -> stage. A name loads a
-- library stage instance (validated against its template's schema).
function M.new(spec)
  template.register_kinds()
  local self = setmetatable({}, Stage)
  if type(spec) == "string" then
    local s = library.load("stage", spec)
    self.name, self.template_name, self.params = spec, s.template, s.params
  elseif type(spec) == "table" then
    if type(spec.template) ~= "string" then error("ns.stage: 'template' must name a topology template", 2) end
    local t = template.load(spec.template)
    local p, problems = schema.validate(spec.params or {}, t.params, { source = "lua", where = "ns.stage",
      resolve = resolve_ref })
    if #problems > 0 then error(table.concat(problems, "\n"), 2) end
    self.name, self.template_name, self.params = spec.name or spec.template, spec.template, p
  else
    error(("ns.stage: expected a stage name or a table, got %s"):format(type(spec)), 2)
  end
  self.template = template.load(self.template_name)
  return self
end

-- M.from_params(name, template_name, params) -> stage: params already
-- validated against the template's schema (SI, defaults filled), as
-- library.check returns them
function M.from_params(name, template_name, params)
  template.register_kinds()
  return setmetatable({ name = name, template_name = template_name, params = params,
                        template = template.load(template_name) }, Stage)
end

-- the schema entry and parent table of a dotted parameter path
local function locate(self, path)
  if type(path) ~= "string" then
    error(("stage '%s': expected a parameter path (a string), got %s"):format(self.name, type(path)), 3)
  end
  local fields, tbl, entry = self.template.params, self.params, nil
  local parts = {}
  for part in path:gmatch "[^.]+" do parts[#parts + 1] = part end
  for i, part in ipairs(parts) do
    entry = fields and fields[part]
    if not entry then
      local cands = {}
      for k in pairs(fields or {}) do cands[#cands + 1] = k end
      local s = schema.suggest(part, cands)
      error(("stage '%s': no parameter '%s'%s"):format(self.name, api.excerpt(table.concat(parts, ".", 1, i)),
        s and (" (did you mean '%s'?)"):format(table.concat(parts, ".", 1, i - 1) .. (i > 1 and "." or "") .. s) or ""), 3)
    end
    if i < #parts then
      if entry[1] ~= "table" then error(("stage '%s': '%s' is not a group of parameters"):format(self.name,
        table.concat(parts, ".", 1, i)), 3) end
      tbl[part] = tbl[part] or {}
      tbl, fields = tbl[part], entry.fields
    end
  end
  return entry, tbl, parts[#parts]
end

-- validates value against the schema entry of path (source: "lua" for a
-- script's value, "template" for an SI number) and stores it
local function assign(self, who, path, value, source)
  if type(path) ~= "string" then error(who .. ": bad argument #1 (parameter path expected)", 2) end
  local entry, tbl, key = locate(self, path)
  local v, problems = schema.validate(value, entry, { source = source, path = path, resolve = resolve_ref })
  if #problems > 0 then error(("stage '%s': %s"):format(self.name, table.concat(problems, "; ")), 2) end
  tbl[key] = v
  self.model = nil
  return self
end

-- stage:set(path, value): value with units ("5 mm"); a bare number where it
-- is not ambiguous (schema.validate, source "lua": zero, dimensionless, kg, N, Hz)
function Stage:set(path, value) return assign(self, "stage:set", path, value, "lua") end

-- stage:set_si(path, x): a number in SI for a quantity (no unit to read: for
-- programs that compute SI values, e.g. tolerance scaling or sampling); the
-- range checks of stage:set apply
function Stage:set_si(path, x)
  if type(x) ~= "number" then error(("stage:set_si: bad argument #2 (number expected, got %s)"):format(type(x)), 2) end
  return assign(self, "stage:set_si", path, x, "template")
end

-- stage:get(path) -> the SI value
function Stage:get(path)
  local _, tbl, key = locate(self, path)
  return tbl[key]
end

-- stage:unit(path) -> the SI unit of a quantity parameter ("m", "Pa"), or nil
function Stage:unit(path)
  local entry = locate(self, path)
  return type(entry) == "table" and schema.unit_of(entry[1]) or nil
end

-- a copy of the stage (parameters independent)
function Stage:copy()
  local o = setmetatable({}, Stage)
  o.name, o.template_name, o.template, o.params = self.name, self.template_name, self.template, deepcopy(self.params)
  return o
end

-- stage:description() -> the compiled-model description (docs/MODEL.md §9)
function Stage:description()
  local d = self.template.build(deepcopy(self.params), build_ctx())
  template.check_files(d, self.template_name)
  d.format = "nanostage-model/1"
  d.stage = self.name
  d.template = self.template_name
  return d
end

-- stage:compile() -> the kernel model (cached until a parameter changes)
function Stage:compile()
  if not self.model then
    -- through pcall, so the message has no position inside this file
    local ok, m = pcall(self.description, self)
    if ok then ok, m = pcall(core.model, m) end
    if not ok then error(("stage '%s': %s"):format(self.name, tostring(m)), 2) end
    self.model = m
  end
  return self.model
end

-- stage:equilibrium() -> the static-equilibrium report; raises an error
-- object (nanostage.errors) on failure
function Stage:equilibrium()
  local eq, msg, kind, code, what, t = self:compile():equilibrium()
  if not eq then error(errors.kernel(("stage '%s': "):format(self.name), msg, kind, code, what, t), 0) end
  return eq
end

-- stage:simulate{...} -> run (nanostage.run); see run.lua for the options
function Stage:simulate(opts)
  return require("nanostage.run").simulate(self, opts or {})
end

-- stage.check_builds(valid, problems): for each valid stage entry of
-- library.check (its second result), builds the model the run compiles
-- (bodies, pads at their design gaps, sensors, trajectory) without
-- integrating; appends "FILE:LINE:COL: message" to problems for each that fails
local VALID = api.list_of("the valid entries of library.check (its second result)",
  api.is("an entry", function(e) return type(e) == "table" and (e.kind ~= "stage" or type(e.value) == "table") end))
function M.check_builds(valid, problems)
  api.arg("stage.check_builds", 1, "valid", valid, VALID)
  api.arg("stage.check_builds", 2, "problems", problems, "table")
  for _, e in ipairs(valid) do
    if e.kind == "stage" then
      local ok, msg = pcall(function() return M.from_params(e.name, e.value.template, e.value.params):compile() end)
      if not ok then problems[#problems + 1] = ("%s: %s"):format(e.at, tostring(msg)) end
    end
  end
  return problems
end

api.methods(Stage, "stage")
M.Stage = Stage
return M
