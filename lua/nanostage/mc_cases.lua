-- The designs of a tolerance Monte Carlo as runs (nanostage.mc,
-- nanostage.linearized): a point of the tolerance parameters as a sweep case
-- (stage:set values; a parameter inside a library reference as a derived
-- component written to the output's library), and a run's metrics as the
-- tolerance file defines them (the per-signal parts, their reduce) with the
-- specifications' verdicts.
--   local cases = require "nanostage.mc_cases"
--   local c = cases.at(spec, values, "nominal", dir .. "/library")
--   local mv = cases.reduce(spec.metrics.pe_mean, { 3e-9, -5e-9 })   -- maxabs: 5e-9
local core = require "nanostage.core"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"
local json = require "nanostage.json"
local rule = require "nanostage.rule"
local sampling = require "nanostage.sampling"
local tolerances = require "nanostage.tolerances"

local M = {}

-- the kinds of the arguments (api.arg)
local SPEC = api.is("a spec of tolerances.resolve", function(v)
  return type(v) == "table" and getmetatable(v) == tolerances.Spec
end)
local STAGE = api.is("a stage (nanostage.stage)", function(v)
  return type(v) == "table" and type(v.set) == "function" and type(v.copy) == "function"
end)
local CASE = api.is("a case {label, set = {{path, value}...}}", function(v)
  if type(v) ~= "table" or type(v.set) ~= "table" then return false end
  for _, kv in ipairs(v.set) do if type(kv) ~= "table" or type(kv[1]) ~= "string" then return false end end
  return true
end)
local METRIC = api.is("a metric of a tolerances spec {name, signals, group, stat, reduce}", function(v)
  if type(v) ~= "table" or type(v.group) ~= "string" or type(v.stat) ~= "string" or type(v.signals) ~= "table"
     or (v.reduce ~= nil and type(v.reduce) ~= "string") then return false end
  for _, s in ipairs(v.signals) do if type(s) ~= "string" then return false end end
  return true
end)
local NUMBERS = api.list_of("a list of numbers", "number")
local SPECIFICATION = api.is("a specification {name, rules = {{metric, op, limit}...}}", function(v)
  if type(v) ~= "table" or type(v.rules) ~= "table" then return false end
  for _, r in ipairs(v.rules) do
    if type(r) ~= "table" or type(r.metric) ~= "string" or type(r.op) ~= "string" then return false end
  end
  return true
end)

local function fail(msg) error(msg, 0) end

-- a value as stage:set takes it: a quantity as "%.17g <SI unit>" (read back
-- bit for bit), a number as is, a choice as written
local function set_value(p, v)
  if p.dist == "choice" then return v end
  if p.unit and p.unit ~= "1" then return ("%.17g %s"):format(v, p.unit) end
  return v
end

-- YAML text of a value for a derived component
local function yaml_value(p, v)
  if p.dist == "choice" then return type(v) == "string" and json.encode(v) or tostring(v) end
  if p.unit and p.unit ~= "1" then return ("\"%.17g %s\""):format(v, p.unit) end
  return ("%.17g"):format(v)
end

-- the derived component of a reference (the parameters sampled inside it):
-- its name, and the file written to libdir/<kind>/<name>.yaml
local function derived(libdir, ref, overrides, tolname)
  local lines = {}
  local function emit(node, indent)
    local keys = {}
    for k in pairs(node) do keys[#keys + 1] = k end
    table.sort(keys)
    for _, k in ipairs(keys) do
      local x = node[k]
      if type(x) == "table" then
        lines[#lines + 1] = ("%s%s:"):format(indent, k)
        emit(x, indent .. "  ")
      else
        lines[#lines + 1] = ("%s%s: %s"):format(indent, k, x)
      end
    end
  end
  local tree = {}
  for _, o in ipairs(overrides) do
    local node = tree
    for i = 1, #o.sub - 1 do
      node[o.sub[i]] = node[o.sub[i]] or {}
      node = node[o.sub[i]]
    end
    node[o.sub[#o.sub]] = o.text
  end
  emit(tree, "")
  local body = table.concat(lines, "\n")
  local name = ("mc_%s_%s"):format(ref.component, core.hash(ref.kind .. "\0" .. ref.component .. "\0" .. body))
  local dir = libdir .. "/" .. ref.kind
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then fail(err) end
  ok, err = core.fs_write_atomic(("%s/%s.yaml"):format(dir, name),
    ("# sampled by nanostage mc (%s)\nkind: %s\nname: %s\nbase: %s\n%s\n"):format(tolname, ref.kind, name,
      ref.component, body))
  if not ok then fail(err) end
  return name
end

-- cases.at(spec, values, label, libdir) -> the sweep case {label, set,
-- values} of the parameter values {path = value} (SI numbers, a choice as
-- written) of a resolved tolerance spec; the derived components of the
-- parameters inside library references are written to libdir (which must
-- be on the search path before the case runs)
function M.at(spec, values, label, libdir)
  api.arg("mc_cases.at", 1, "spec", spec, SPEC)
  api.arg("mc_cases.at", 2, "values", values, "table")
  api.arg("mc_cases.at", 3, "label", label, "string")
  api.arg("mc_cases.at", 4, "libdir", libdir, "string")
  for _, p in ipairs(spec.params) do
    local v = values[p.path]
    if v == nil or (p.dist ~= "choice" and type(v) ~= "number") then
      fail(("mc_cases.at: values: %s is %s, expected %s"):format(p.path, v == nil and "missing" or type(v),
        p.dist == "choice" and "one of its choices" or "a number (SI)"))
    end
  end
  local set, refs, order = {}, {}, {}
  for _, p in ipairs(spec.params) do
    local v = values[p.path]
    if p.ref then
      local r = refs[p.stage_path]
      if not r then
        r = { ref = p.ref, overrides = {} }
        refs[p.stage_path], order[#order + 1] = r, p.stage_path
      end
      r.overrides[#r.overrides + 1] = { sub = p.ref.sub, text = yaml_value(p, v) }
    else
      set[#set + 1] = { p.path, set_value(p, v) }
    end
  end
  for _, sp in ipairs(order) do
    set[#set + 1] = { sp, derived(libdir, refs[sp].ref, refs[sp].overrides, spec.name) }
  end
  return { label = label, set = set, values = values }
end

-- cases.point(spec, factors, urow, label, libdir) -> the case of one unit
-- design point (sampling.point), and the parameters' numbers for the regression
function M.point(spec, factors, urow, label, libdir)
  api.arg("mc_cases.point", 1, "spec", spec, SPEC)
  local values, numbers = sampling.point(factors, urow)
  return M.at(spec, values, label, libdir), numbers
end

-- cases.apply(stage, case): the case's values set on stage (as sweep.run sets them)
function M.apply(stage, case)
  api.arg("mc_cases.apply", 1, "stage", stage, STAGE)
  api.arg("mc_cases.apply", 2, "case", case, CASE)
  for _, kv in ipairs(case.set) do stage:set(kv[1], kv[2]) end
  return stage
end

-- cases.parts(metrics, m) -> {value per signal of metric m} from a run's
-- metrics (analysis.metrics); raises naming the metric when a run has no
-- such signal, group or statistic
function M.parts(metrics, m)
  api.arg("mc_cases.parts", 1, "metrics", metrics, "table")
  api.arg("mc_cases.parts", 2, "m", m, METRIC)
  local out = {}
  for i, s in ipairs(m.signals) do
    local v = analysis.value(metrics, s, m.group, m.stat)
    if v == nil then
      fail(("mc: metric '%s': the runs have no %s %s of %s (signals: %s)"):format(m.name, m.group, m.stat, s,
        table.concat(metrics._info and metrics._info.signals or {}, ", ")))
    end
    out[i] = v
  end
  return out
end

-- cases.reduce(m, parts) -> the value of metric m from its per-signal parts:
-- maxabs the largest |part|, max, min
function M.reduce(m, parts)
  api.arg("mc_cases.reduce", 1, "m", m, METRIC)
  api.arg("mc_cases.reduce", 2, "parts", parts, NUMBERS)
  local out
  for _, v in ipairs(parts) do
    if m.reduce == "maxabs" then v = math.abs(v) end
    if out == nil then out = v
    elseif m.reduce == "min" then out = math.min(out, v)
    else out = math.max(out, v) end
  end
  return out
end

-- cases.meets(s, mv) -> whether metric values mv {name = value} meet
-- specification s (every rule holds, by nanostage.rule)
function M.meets(s, mv)
  api.arg("mc_cases.meets", 1, "s", s, SPECIFICATION)
  api.arg("mc_cases.meets", 2, "mv", mv, "table")
  for _, r in ipairs(s.rules) do
    if mv[r.metric] == nil or not rule.holds { r.metric, mv[r.metric], r.op, r.limit } then return false end
  end
  return true
end

return M
