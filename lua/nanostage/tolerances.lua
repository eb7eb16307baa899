-- The library kind `tolerances` (docs/MONTE_CARLO.md): the stage a tolerance
-- Monte Carlo applies to, each parameter's distribution by its schema path
-- (into a referenced component too: flatness.bm_y.tolerance), correlated
-- groups, the metrics and the specifications over them. The static part is
-- the kind's schema; what depends on the stage (paths, units, ranges,
-- choices) is checked by M.resolve, the kind's check, so every problem has
-- its file:line:col. M.resolve also gives mc.lua the parameters in SI.
--   local tol = require "nanostage.tolerances"
--   local spec, problems = tol.resolve(library.load("tolerances", "s5_packaging_tolerances"))
local core = require "nanostage.core"
local analysis = require "nanostage.analysis"
local library = require "nanostage.library"
local schema = require "nanostage.schema"
local api = require "nanostage.api"

local M = {}

-- the metatable of a resolved spec (sampling.factors takes only these)
M.Spec = {}

M.DISTRIBUTIONS = { "normal", "uniform", "truncated_normal", "choice" }
M.METHODS = { "random", "lhs", "sobol" }
M.REDUCE = { "max", "maxabs", "min" }
M.OPS = { "<", "<=", ">", ">=" }

local STATS = { "min", "max", "maxabs", "p2p", "mean", "std", "rms" }
local GROUPS = {}
for _, g in ipairs(analysis.groups) do GROUPS[#GROUPS + 1] = g end
for _, g in ipairs(analysis.derived) do GROUPS[#GROUPS + 1] = g end

-- the kind's schema (the stage-dependent parts are mappings checked by M.resolve)
M.schema = {
  stage = { "ref:stage", required = true, doc = "the library stage the tolerances apply to" },
  parameters = { "table", required = true,
                 doc = "parameter path (nanostage describe TEMPLATE; through a reference: flatness.bm_y.tolerance) "
                   .. "→ {dist, sigma | half_width | lower, upper | values, weights, nominal, component}" },
  groups = { "list", default = {}, doc = "correlated groups of normal parameters", of = { "table", fields = {
    name = { "string", required = true, doc = "the group's name (a factor of the Sobol' indices)" },
    parameters = { "list", required = true, of = { "string" }, doc = "paths of normal parameters" },
    correlation = { "list", required = true, of = { "list", of = { "number", range = { -1, 1 } } },
                    doc = "the correlation matrix (symmetric, positive definite, ones on the diagonal)" },
  } } },
  metrics = { "table", required = true,
              doc = "name → {signals, group, stat, reduce}: a number per run from its phase metrics" },
  specifications = { "table", required = true,
                     doc = "name → list of rules {metric, op, limit}: a run meets it when every rule holds" },
  simulate = { "table", default = {}, doc = "options of stage:simulate", fields = {
    trajectory = { "ref:trajectory", optional = true, doc = "a library trajectory (default: the stage's)" },
    integrator = { "enum", values = { "adams", "bdf_dense", "bdf_klu", "erk", "erk8" }, optional = true, doc = "integrator" },
    tol_scale = { "number", optional = true, range = { 0 }, open = true, doc = "multiplies every tolerance" },
  } },
  sampling = { "table", default = {}, doc = "defaults of nanostage mc's -n, --seed, --method", fields = {
    n = { "integer", default = 32, range = { 2, 1000000 }, doc = "base samples N (Saltelli: N (k + 2) runs)" },
    seed = { "integer", default = 1, range = { 1, 4294967295 }, doc = "MT19937 seed (random, lhs, bootstrap)" },
    method = { "enum", values = M.METHODS, default = "sobol", doc = "random, lhs (Latin hypercube) or sobol" },
    indices = { "boolean", default = true, doc = "Saltelli design for Sobol' indices (false: N runs, SRC only)" },
    bootstrap = { "integer", default = 1000, range = { 0, 100000 }, doc = "bootstrap resamples of the intervals" },
  } },
}

local METRIC_FIELDS = {
  signals = { "list", required = true, of = { "string" }, doc = "error signals (e_x, e_y, ...)" },
  group = { "enum", values = GROUPS, required = true, doc = "phase group (PE, PE0 = PE less SB, St, ...)" },
  stat = { "enum", values = STATS, required = true, doc = "statistic of the group" },
  reduce = { "enum", values = M.REDUCE, default = "maxabs", doc = "over the signals: max, maxabs (largest |v|), min" },
}

local function sorted_keys(t)
  local ks = {}
  for k in pairs(t) do ks[#ks + 1] = k end
  table.sort(ks, function(a, b) return tostring(a) < tostring(b) end)
  return ks
end

local function is_map(v)
  return type(v) == "table" and (next(v) == nil or #v == 0)
end

-- validates value against fields; appends {keys .. first key of the message,
-- message} to problems for each problem; returns the validated value
-- (a library reference among the values must name a component of the library)
local function resolve_ref(kind, name)
  local idx = library.index()
  if idx[kind] and idx[kind][name] then return true end
  local names = {}
  for n in pairs(idx[kind] or {}) do names[#names + 1] = n end
  table.sort(names)
  local s = schema.suggest(name, names)
  return nil, ("unknown %s '%s'%s"):format(kind, tostring(name), s and (" (did you mean '%s'?)"):format(s) or "")
end
local function validate_into(problems, keys, value, fields)
  local v, ps = schema.validate(value, fields, { source = "yaml", resolve = resolve_ref })
  for _, p in ipairs(ps) do
    local key = p:match "^([^:%[%.]+)[:%[%.]"
    local at = { table.unpack(keys) }
    if key and type(value) == "table" and value[key] ~= nil then
      at[#at + 1] = key
      if p:sub(1, #key + 2) == key .. ": " then p = p:sub(#key + 3) end
    end
    problems[#problems + 1] = { at, p }
  end
  return v, #ps == 0
end

-- the schema fields and SI values of a stage: fields of its template, params
local function stage_info(name)
  local raw = library.get("stage", name)
  local sch, err = library.schema("stage", raw)
  if not sch then return nil, err end
  local ok, v = pcall(library.load, "stage", name)
  if not ok then return nil, tostring(v) end
  return { fields = sch.params.fields, params = v.params, template = raw.template }
end

-- the schema entry of a parameter path on a stage: {entry, nominal (SI),
-- stage_path (what the case sets), ref = {kind, component, sub = {keys}} for
-- a path through a library reference}, or nil, message
local function locate(info, path, component)
  local parts = {}
  for p in path:gmatch "[^.]+" do parts[#parts + 1] = p end
  local fields, values, i = info.fields, info.params, 1
  while i <= #parts do
    local part = parts[i]
    local e = type(fields) == "table" and fields[part]
    if not e then
      local cands = {}
      for k in pairs(fields or {}) do cands[#cands + 1] = k end
      table.sort(cands)
      local prefix = table.concat(parts, ".", 1, i - 1)
      local s = schema.suggest(part, cands)
      return nil, ("no parameter '%s' in the template %s%s"):format(table.concat(parts, ".", 1, i), info.template,
        s and (" (did you mean '%s'?)"):format((prefix ~= "" and prefix .. "." or "") .. s) or "")
    end
    if i == #parts then
      if component then return nil, "'component' applies to a path through a library reference (e.g. flatness.bm_y.tolerance)" end
      return { entry = e, nominal = type(values) == "table" and values[part] or nil, stage_path = path }
    end
    if e[1]:match "^ref:" then
      local kind = e[1]:sub(5)
      local name = component or (type(values) == "table" and values[part])
      if type(name) ~= "string" then return nil, ("'%s' names no %s"):format(table.concat(parts, ".", 1, i), kind) end
      local okg, raw = pcall(library.get, kind, name)
      if not okg then return nil, tostring(raw) end
      local sch, err = library.schema(kind, raw)
      if not sch then return nil, err end
      local okl, val = pcall(library.load, kind, name)
      if not okl then return nil, tostring(val) end
      local sub = table.move(parts, i + 1, #parts, 1, {})
      local f, v = sch, val
      for j, k in ipairs(sub) do
        local se = f[k]
        if not se then
          local cands = {}
          for c in pairs(f) do cands[#cands + 1] = c end
          local s = schema.suggest(k, cands)
          return nil, ("no parameter '%s' in the %s '%s'%s"):format(table.concat(sub, ".", 1, j), kind, name,
            s and (" (did you mean '%s'?)"):format(s) or "")
        end
        if j < #sub then
          if se[1] ~= "table" or not se.fields then
            return nil, ("'%s' of the %s '%s' is not a group of parameters"):format(table.concat(sub, ".", 1, j), kind, name)
          end
          f, v = se.fields, type(v) == "table" and v[k] or nil
        else
          return { entry = se, nominal = type(v) == "table" and v[k] or nil,
                   stage_path = table.concat(parts, ".", 1, i),
                   ref = { kind = kind, component = name, sub = sub } }
        end
      end
    end
    if e[1] ~= "table" or not e.fields then
      return nil, ("'%s' is not a group of parameters"):format(table.concat(parts, ".", 1, i))
    end
    fields, values, i = e.fields, type(values) == "table" and values[part] or nil, i + 1
  end
end

local function fmt_si(x, unit) return ("%.6g%s"):format(x, unit and unit ~= "1" and (" " .. unit) or "") end

-- whether x lies in an entry's range (its open ends excluded)
local function in_range(entry, x)
  local r = entry.range
  if not r then return true end
  local lo, hi = r[1] or r.lo, r[2] or r.hi
  local open = entry.open
  if lo and ((open == true or open == "lo") and x <= lo or x < lo) then return false end
  if hi and ((open == true or open == "hi") and x >= hi or x > hi) then return false end
  return true
end

local function range_text(entry, unit)
  local r = entry.range
  local lo, hi = r[1] or r.lo, r[2] or r.hi
  return ("[%s, %s]%s"):format(lo and ("%.6g"):format(lo) or "-inf", hi and ("%.6g"):format(hi) or "inf",
    unit and unit ~= "1" and (" " .. unit) or "")
end

-- one parameter: its distribution validated against the parameter's type;
-- returns {path, dist, entry, nominal (the centre, SI), sigma, half_width,
-- lower, upper, values (SI), raw_values (as written), weights, stage_path, ref}
local function resolve_param(info, path, spec, problems)
  local keys = { "parameters", path }
  if not is_map(spec) then
    problems[#problems + 1] = { keys, ("expected a mapping {dist: %s, ...}"):format(table.concat(M.DISTRIBUTIONS, " | ")) }
    return nil
  end
  local dist = spec.dist
  local okd = false
  for _, d in ipairs(M.DISTRIBUTIONS) do okd = okd or d == dist end
  if not okd then
    local s = schema.suggest(type(dist) == "string" and dist or nil, M.DISTRIBUTIONS)
    problems[#problems + 1] = { dist == nil and keys or { "parameters", path, "dist" },
      dist == nil and ("missing required key 'dist' (%s)"):format(table.concat(M.DISTRIBUTIONS, ", "))
      or ("expected one of %s, found '%s'%s"):format(table.concat(M.DISTRIBUTIONS, ", "), tostring(dist),
        s and (" (did you mean '%s'?)"):format(s) or "") }
    return nil
  end
  if spec.component ~= nil and type(spec.component) ~= "string" then
    problems[#problems + 1] = { { "parameters", path, "component" }, "expected the name of a library component" }
    return nil
  end
  local loc, err = locate(info, path, spec.component)
  if not loc then
    problems[#problems + 1] = { keys, err }
    return nil
  end
  local e = loc.entry
  local t = e[1]
  local unit = schema.unit_of(t)
  local continuous = unit ~= nil or t == "number"
  local fields = { dist = { "enum", values = M.DISTRIBUTIONS }, component = { "string", optional = true } }
  if dist == "choice" then
    local elem = {}
    for k, x in pairs(e) do if k ~= "default" and k ~= "optional" and k ~= "required" then elem[k] = x end end
    fields.values = { "list", required = true, of = elem, doc = "the choices" }
    fields.weights = { "list", optional = true, of = { "number", range = { 0 }, open = true }, doc = "relative weights" }
  else
    if not continuous or e.n then
      problems[#problems + 1] = { { "parameters", path, "dist" }, ("%s is a %s parameter: only 'choice' applies"):format(
        path, e.n and ("list-of-%d"):format(e.n) or t) }
      return nil
    end
    local pos = { t, range = { 0 }, open = true }
    fields.nominal = { t, optional = true, doc = "the centre (default: the stage's value)" }
    if dist == "normal" or dist == "truncated_normal" then fields.sigma = { t, required = true, range = { 0 }, open = true } end
    if dist == "uniform" then fields.half_width = pos end
    if dist == "uniform" then fields.half_width.required = true end
    if dist == "truncated_normal" then
      fields.lower = { t, required = true, doc = "lower bound, from the centre" }
      fields.upper = { t, required = true, doc = "upper bound, from the centre" }
    end
  end
  local v, ok = validate_into(problems, keys, spec, fields)
  if not ok then return nil end
  local p = { path = path, dist = dist, entry = e, stage_path = loc.stage_path, ref = loc.ref, unit = unit }
  if dist == "choice" then
    if #v.values == 0 then
      problems[#problems + 1] = { { "parameters", path, "values" }, "expected at least one choice" }
      return nil
    end
    if v.weights and #v.weights ~= #v.values then
      problems[#problems + 1] = { { "parameters", path, "weights" },
        ("expected %d weights (one per value), found %d"):format(#v.values, #v.weights) }
      return nil
    end
    p.values, p.raw_values, p.weights = v.values, spec.values, v.weights
    return p
  end
  local c = v.nominal or loc.nominal
  if type(c) ~= "number" then
    problems[#problems + 1] = { keys, ("the stage gives %s no value: set 'nominal'%s"):format(path,
      loc.ref and " (or 'component', a component that has it)" or "") }
    return nil
  end
  p.nominal, p.sigma, p.half_width, p.lower, p.upper = c, v.sigma, v.half_width, v.lower, v.upper
  local lo, hi = -math.huge, math.huge
  if dist == "uniform" then lo, hi = c - v.half_width, c + v.half_width end
  if dist == "truncated_normal" then
    if not (v.lower < v.upper) then
      problems[#problems + 1] = { { "parameters", path, "upper" }, ("expected a bound above lower (%s), found %s")
        :format(fmt_si(v.lower, unit), fmt_si(v.upper, unit)) }
      return nil
    end
    lo, hi = c + v.lower, c + v.upper
  end
  if e.range and not (in_range(e, lo) and in_range(e, hi)) then
    problems[#problems + 1] = { { "parameters", path, "dist" }, ("the %s values of %s reach %s .. %s, outside "
      .. "its range %s%s"):format(dist, path, fmt_si(lo, unit), fmt_si(hi, unit), range_text(e, unit),
        dist == "normal" and " (a normal is unbounded: use truncated_normal)" or "") }
    return nil
  end
  return p
end

-- the metrics: name → {name, signals, group, stat, reduce, unit = "m" | "rad"}
local function resolve_metrics(raw, problems)
  local out = {}
  if not is_map(raw) or next(raw) == nil then
    problems[#problems + 1] = { { "metrics" }, "metrics: expected a mapping name → {signals, group, stat, reduce}" }
    return out
  end
  for _, name in ipairs(sorted_keys(raw)) do
    local keys = { "metrics", name }
    local v, ok = validate_into(problems, keys, raw[name], METRIC_FIELDS)
    if ok then
      local unit
      for i, s in ipairs(v.signals) do
        if not s:match "^e_" then
          problems[#problems + 1] = { keys, ("signals[%d]: expected an error signal (e_x, e_y, e_thz, e_mx, ...), found '%s'"):format(i, s) }
          ok = false
        else
          local u = analysis.si_unit(s)
          if unit and u ~= unit then
            problems[#problems + 1] = { keys, ("signals: lengths and angles mixed (%s is in %s, the others in %s)"):format(s, u, unit) }
            ok = false
          end
          unit = unit or u
        end
      end
      if #v.signals == 0 then
        problems[#problems + 1] = { keys, "signals: expected at least one signal" }
        ok = false
      end
      if ok then
        v.name, v.unit = name, unit
        out[name] = v
      end
    end
  end
  return out
end

-- the specifications: a list, sorted by name, of {name, rules = {{metric, op, limit (SI)}}}
local function resolve_specs(raw, metrics, problems)
  local out = {}
  if not is_map(raw) or next(raw) == nil then
    problems[#problems + 1] = { { "specifications" }, "specifications: expected a mapping name → list of rules {metric, op, limit}" }
    return out
  end
  local mnames = sorted_keys(metrics)
  for _, name in ipairs(sorted_keys(raw)) do
    local rules = raw[name]
    if type(rules) ~= "table" or #rules == 0 then
      problems[#problems + 1] = { { "specifications", name }, "expected a list of rules {metric, op, limit}" }
    else
      local spec = { name = name, rules = {} }
      for i, r in ipairs(rules) do
        local keys = { "specifications", name, i }
        local v, ok = validate_into(problems, keys, r, { metric = { "string", required = true },
          op = { "enum", values = M.OPS, required = true }, limit = { "string", required = true } })
        if ok then
          local m = metrics[v.metric]
          if not m then
            local s = schema.suggest(v.metric, mnames)
            problems[#problems + 1] = { { "specifications", name, i, "metric" }, ("no metric '%s'%s"):format(
              v.metric, s and (" (did you mean '%s'?)"):format(s) or (" (metrics: %s)"):format(table.concat(mnames, ", "))) }
          else
            local lv, lok = validate_into(problems, keys, { limit = r.limit },
              { limit = { m.unit == "rad" and "angle" or "length", required = true } })
            if lok then spec.rules[#spec.rules + 1] = { metric = v.metric, op = v.op, limit = lv.limit, text = r.limit } end
          end
        end
      end
      out[#out + 1] = spec
    end
  end
  return out
end

-- M.resolve(v) -> spec, problems: v a validated tolerances component (SI,
-- defaults; library.load or library.check). spec = {stage, params = {sorted by
-- path}, groups = {{name, members = {param}, correlation, cholesky}},
-- metrics = {name = ...}, metric_names, specs = {...}, simulate, sampling};
-- problems = {{keys, message}} (keys into the file, for its file:line:col;
-- the kind's check).
local function is_component(v)
  if type(v) ~= "table" or type(v.stage) ~= "string" or type(v.sampling) ~= "table" then return false end
  if v.simulate ~= nil and type(v.simulate) ~= "table" then return false end
  if v.groups ~= nil then
    if type(v.groups) ~= "table" then return false end
    for _, g in ipairs(v.groups) do
      if type(g) ~= "table" or type(g.name) ~= "string" or type(g.parameters) ~= "table" or type(g.correlation) ~= "table" then
        return false
      end
      for _, p in ipairs(g.parameters) do if type(p) ~= "string" then return false end end
      for _, row in ipairs(g.correlation) do
        if type(row) ~= "table" then return false end
        for _, x in ipairs(row) do if type(x) ~= "number" then return false end end
      end
    end
  end
  return true
end
local COMPONENT = api.is("a validated tolerances component (library.load)", is_component)

function M.resolve(v)
  api.arg("tolerances.resolve", 1, "v", v, COMPONENT)
  local problems = {}
  local info, err = stage_info(v.stage)
  if not info then return nil, { { { "stage" }, err } } end
  local spec = { stage = v.stage, params = {}, by_path = {}, groups = {}, simulate = v.simulate, sampling = v.sampling,
                 name = v.name }
  if not is_map(v.parameters) or next(v.parameters) == nil then
    problems[#problems + 1] = { { "parameters" }, "parameters: expected a mapping path → {dist, ...}" }
  else
    for _, path in ipairs(sorted_keys(v.parameters)) do
      local p = resolve_param(info, path, v.parameters[path], problems)
      if p then
        spec.params[#spec.params + 1], spec.by_path[path] = p, p
      end
    end
  end
  local in_group = {}
  for gi, g in ipairs(v.groups or {}) do
    local members, ok = {}, true
    for i, path in ipairs(g.parameters) do
      local p = spec.by_path[path]
      if not p then
        problems[#problems + 1] = { { "groups", gi, "parameters" }, ("parameters[%d]: '%s' is not in parameters"):format(i, path) }
        ok = false
      elseif p.dist ~= "normal" then
        problems[#problems + 1] = { { "groups", gi, "parameters" }, ("parameters[%d]: '%s' is %s; a correlated group "
          .. "takes normal parameters"):format(i, path, p.dist) }
        ok = false
      elseif in_group[path] then
        problems[#problems + 1] = { { "groups", gi, "parameters" }, ("parameters[%d]: '%s' is already in the group '%s'")
          :format(i, path, in_group[path]) }
        ok = false
      else
        members[i] = p
        in_group[path] = g.name
      end
    end
    local n, C = #g.parameters, g.correlation
    if ok and #C ~= n then
      problems[#problems + 1] = { { "groups", gi, "correlation" }, ("expected %d rows (one per parameter), found %d"):format(n, #C) }
      ok = false
    end
    for i = 1, ok and n or 0 do
      if #C[i] ~= n then
        problems[#problems + 1] = { { "groups", gi, "correlation" }, ("correlation[%d]: expected %d entries, found %d"):format(i, n, #C[i]) }
        ok = false
      elseif C[i][i] ~= 1 then
        problems[#problems + 1] = { { "groups", gi, "correlation" }, ("correlation[%d][%d]: expected 1 on the diagonal, found %g"):format(i, i, C[i][i]) }
        ok = false
      end
    end
    if ok then
      local S = {}
      for i = 1, n do
        S[i] = {}
        for j = 1, n do S[i][j] = C[i][j] * members[i].sigma * members[j].sigma end
      end
      local L, cerr = core.cholesky(S)
      if not L then
        problems[#problems + 1] = { { "groups", gi, "correlation" }, cerr }
      else
        spec.groups[#spec.groups + 1] = { name = g.name, members = members, correlation = C, cholesky = L }
      end
    end
  end
  spec.in_group = in_group
  spec.metrics = resolve_metrics(v.metrics, problems)
  spec.metric_names = sorted_keys(spec.metrics)
  spec.specs = resolve_specs(v.specifications, spec.metrics, problems)
  return setmetatable(spec, M.Spec), problems
end

-- registers the kind with the library (nanostage.template's register_kinds)
function M.register()
  library.register_kind("tolerances", M.schema, function(v)
    local _, problems = M.resolve(v)
    return problems
  end)
end

return M
