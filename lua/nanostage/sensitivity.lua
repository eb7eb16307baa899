-- Parametric sensitivities of a stage (docs/SENSITIVITY.md): a stage
-- parameter (its schema path, as stage:set takes it) becomes the model fields
-- it moves, found by building the model description at p ± h and comparing
-- (every changed number must be a field the kernel can move during a run:
-- kernel/src/sensitivity.c); one run with CVODES forward sensitivities then
-- gives ∂e/∂p of every error signal and the gradients of the smooth metrics.
local json = require "nanostage.json"
local core = require "nanostage.core"
local errors = require "nanostage.errors"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"
local run = require "nanostage.run"

local M = {}

-- the metrics whose gradients are reported: per phase group, mean, std, rms
M.groups = { "Sca", "Scw", "St", "PE" }
M.stats = { "mean", "std", "rms" }

-- the kinds of the arguments (api.arg)
local STAGE = api.is("a stage (nanostage.stage)", function(v)
  return type(v) == "table" and type(v.compile) == "function" and type(v.copy) == "function"
    and type(v.get) == "function" and type(v.template) == "table"
end)
local RESULT = api.is("a result of sensitivity.analyze", function(v)
  return type(v) == "table" and type(v.params) == "table" and type(v.signals) == "table"
    and type(v.gradients) == "table" and type(v.values) == "table"
end)
local PATHS = api.list_of("a list of parameter names (strings)", "string")
local PARAMS = api.list_of("a list of resolved parameters (sensitivity.parameter)",
  api.record("a parameter {name, pbar, targets}", { name = "string", pbar = "number", targets = "table" }))

local function fail(msg, what) errors.raise { kind = "input", msg = msg, what = what or "" } end

-- the changed numbers between two descriptions: {path = {a, b, where}}, where
-- = {list, index, key...} for the known fields
local function diff(a, b, path, out)
  if type(a) ~= type(b) then
    out[#out + 1] = { path = path, a = a, b = b }
  elseif type(a) == "table" then
    local keys = {}
    for k in pairs(a) do keys[k] = true end
    for k in pairs(b) do keys[k] = true end
    for k in pairs(keys) do
      diff(a[k], b[k], path .. (math.type(k) and ("[" .. k .. "]") or ("." .. tostring(k))), out)
    end
  elseif a ~= b then
    out[#out + 1] = { path = path, a = a, b = b }
  end
  return out
end

-- the kernel target of one changed description number, or nil
local ELEMENT_FIELDS = { ["load.a"] = "pad.load.a", ["load.k0"] = "pad.load.k0", c = "pad.c",
                         ["preload.P0"] = "pad.P0", h0 = "pad.h0" }
local function target_of(desc, path)
  local i, c = path:match "^%.markers%[(%d+)%]%.p%[(%d)%]$"
  if i then return { kind = "marker.p", object = desc.markers[tonumber(i)].name, comp = tonumber(c) - 1 } end
  i = path:match "^%.bodies%[(%d+)%]%.mass$"
  if i then return { kind = "body.mass", object = desc.bodies[tonumber(i)].name, comp = 0 } end
  local rest
  i, rest = path:match "^%.elements%[(%d+)%]%.(.+)$"
  if not i then return nil end
  local e = desc.elements[tonumber(i)]
  if e.kind == "pad" and ELEMENT_FIELDS[rest] then return { kind = ELEMENT_FIELDS[rest], object = e.name, comp = 0 } end
  local KC, j = rest:match "^([KC])%[(%d+)%]$"
  if e.kind == "bushing" and KC then
    j = tonumber(j)
    -- a diagonal of 6 or a full row-major 6 × 6
    return { kind = "bushing." .. KC, object = e.name, comp = #e[KC] == 6 and 7 * (j - 1) or j - 1 }
  end
  return nil
end

-- the numbers of a surface's map that the map is linear in (its amplitudes,
-- lua/bindings/map.c's description): a change of them all by one ratio is a
-- change of the surface's amplitude factor (the kernel's surface.amp)
local AMPLITUDE = { "^pv$", "^components%[%d+%]%.amplitude$", "^a0$", "^a_u$", "^a_v$", "^a_uu$", "^a_vv$", "^a_uv$",
                    "^z%[%d+%]%[%d+%]$", "^height_unit$" }
local function map_amplitude(rest)
  for _, pat in ipairs(AMPLITUDE) do
    if rest:match(pat) then return true end
  end
  return false
end

-- a model field by its kernel kind: the description's value of it
local FIELD = {
  ["marker.p"] = { "markers", function(o, c) return o.p[c + 1] end, 3 },
  ["body.mass"] = { "bodies", function(o) return o.mass end, 1 },
  ["pad.load.a"] = { "elements", function(o) return o.load and o.load.a end, 1 },
  ["pad.load.k0"] = { "elements", function(o) return o.load and o.load.k0 end, 1 },
  ["pad.c"] = { "elements", function(o) return o.c end, 1 },
  ["pad.P0"] = { "elements", function(o) return o.preload and o.preload.P0 end, 1 },
  ["pad.h0"] = { "elements", function(o) return o.h0 end, 1 },
  ["bushing.K"] = { "elements", function(o, c) return o.K and (#o.K == 6 and (c % 7 == 0 and o.K[c // 7 + 1] or 0) or o.K[c + 1]) end, 36 },
  ["bushing.C"] = { "elements", function(o, c) return o.C and (#o.C == 6 and (c % 7 == 0 and o.C[c // 7 + 1] or 0) or o.C[c + 1]) end, 36 },
  ["surface.amp"] = { "surfaces", function() return 1 end, 1 },
}
M.kinds = {}
for k in pairs(FIELD) do M.kinds[#M.kinds + 1] = k end
table.sort(M.kinds)

-- a model-field parameter "KIND:OBJECT" or "KIND:OBJECT[COMP]" (COMP from 0;
-- OBJECT may hold * for any characters: every matching object, one weight
-- each) -> the parameter, nominal = the first field's value
local function field_parameter(stage, name)
  local kind, object, comp = name:match "^([%w.]+):([^%[]+)%[?(%d*)%]?$"
  local F = kind and FIELD[kind]
  if not F then
    fail(("sensitivity parameter '%s': a model field is KIND:OBJECT[COMP] with KIND one of %s"):format(
      name, table.concat(M.kinds, ", ")), name)
  end
  comp = comp ~= "" and tonumber(comp) or 0
  if comp >= F[3] then fail(("sensitivity parameter '%s': component %d, expected 0 to %d"):format(name, comp, F[3] - 1), name) end
  local pat = "^" .. object:gsub("[%^%$%(%)%%%.%[%]%+%-%?]", "%%%0"):gsub("%*", ".*") .. "$"
  local desc = stage:description()
  local targets, nominal = {}, nil
  for _, o in ipairs(desc[F[1]]) do
    local v = o.name:match(pat) and F[2](o, comp)
    if v then
      targets[#targets + 1] = { kind = kind, object = o.name, comp = comp, weight = 1 }
      nominal = nominal or v
    end
  end
  if #targets == 0 then
    local names = {}
    for _, o in ipairs(desc[F[1]]) do if F[2](o, comp) then names[#names + 1] = o.name end end
    local s = require("nanostage.schema").suggest(object, names)
    fail(("stage '%s': sensitivity parameter '%s': no %s named '%s'%s"):format(stage.name, name,
      F[1] == "markers" and "marker" or F[1] == "bodies" and "body" or F[1] == "surfaces" and "surface"
        or "element with " .. kind, object,
      s and (" (did you mean '%s:%s'?)"):format(kind, s) or ""), name)
  end
  return { name = name, nominal = nominal, pbar = nominal ~= 0 and math.abs(nominal) or 1, targets = targets }
end

-- a stage's scale of a parameter at nominal value v: |v|, or 10 mm (0.01 in
-- SI) at zero (the step of the paper's offset sweeps)
local function scale_of(v) return v ~= 0 and math.abs(v) or 0.01 end

-- sensitivity.parameter(stage, path) -> {name = path, nominal, pbar, targets =
-- {{kind, object, comp, weight}...}}: the model fields the parameter moves,
-- by central differences of the description over ±1e-4·pbar (exact for the
-- linear maps of offsets). Raises an input error for an unknown path (with
-- stage:set's "did you mean"), a parameter that is not a number, one that
-- changes nothing, or one that changes a number no run can move (named).
-- A path KIND:OBJECT[COMP] names model fields directly (body.mass:slider,
-- pad.c:AB_bs_h_*, surface.amp:base_plane): weight 1, pbar the nominal value.
function M.parameter(stage, path)
  api.arg("sensitivity.parameter", 1, "stage", stage, STAGE)
  api.arg("sensitivity.parameter", 2, "path", path, "string")
  if path:find(":", 1, true) then return field_parameter(stage, path) end
  local ok, v = pcall(stage.get, stage, path)
  if not ok then fail(tostring(v), path) end
  if math.type(v) == nil then
    fail(("stage '%s': sensitivity parameter '%s' is %s, expected a number (a length, mass, stiffness, ...)")
      :format(stage.name, path, type(v) == "nil" and "not set" or "a " .. type(v)), path)
  end
  return M.parameter_at(stage, path, v, function(s, x) s:set_si(path, x) end)
end

-- sensitivity.increment(v) -> h: the increment of the description's
-- differences at value v, 1e-4 of the parameter's scale (|v|, 10 mm at zero);
-- sensitivity.parameter_at sets v + h and v − h
function M.increment(v)
  api.arg("sensitivity.increment", 1, "v", v, "number")
  return 1e-4 * scale_of(v)
end

-- sensitivity.parameter_at(stage, name, v, set) -> the parameter as
-- sensitivity.parameter returns it, for a value v (SI) that set(copy, x)
-- applies to a copy of stage (a parameter stage:set cannot reach: one
-- inside a library component, nanostage.linearized). The model fields by
-- central differences of the description over ±1e-4·pbar, pbar = |v| (10 mm
-- at zero); the numbers a surface's flatness map is linear in (PV,
-- amplitudes, coefficients), changed by one ratio, are its amplitude factor
-- surface.amp. Raises an input error naming name as sensitivity.parameter.
function M.parameter_at(stage, name, v, set)
  api.arg("sensitivity.parameter_at", 1, "stage", stage, STAGE)
  api.arg("sensitivity.parameter_at", 2, "name", name, "string")
  api.arg("sensitivity.parameter_at", 3, "v", v, "number")
  api.arg("sensitivity.parameter_at", 4, "set", set, "function")
  local pbar = scale_of(v)
  local h = M.increment(v)
  local function desc_at(x)
    local s = stage:copy()
    local okset, e = pcall(set, s, x)
    if not okset then fail(("sensitivity parameter '%s' at %.17g: %s"):format(name, x, tostring(e)), name) end
    return s:description()
  end
  local dp, dm = desc_at(v + h), desc_at(v - h)
  dp.rated_gaps, dm.rated_gaps = nil, nil -- the summary's record of the design gaps, not the model's
  local changes = diff(dm, dp, "", {})
  if #changes == 0 then
    fail(("stage '%s': sensitivity parameter '%s' changes nothing in the model"):format(stage.name, name), name)
  end
  table.sort(changes, function(a, b) return a.path < b.path end)
  local targets, amp = {}, {}
  local function refuse(c, why)
    fail(("stage '%s': sensitivity parameter '%s' changes the model's %s (%s to %s), which a run cannot move%s: "
      .. "the supported fields are marker offsets, masses, pad loads, damping, preloads and gaps, bushing K and C, "
      .. "the amplitude of a flatness map (docs/SENSITIVITY.md)"):format(stage.name, name, c.path:sub(2),
      tostring(c.a), tostring(c.b), why or ""), name)
  end
  for _, c in ipairs(changes) do
    local numeric = math.type(c.a) and math.type(c.b)
    local si, rest = c.path:match "^%.surfaces%[(%d+)%]%.map%.(.+)$"
    if numeric and si and map_amplitude(rest) then
      local mid = (c.a + c.b) / 2
      if mid == 0 then refuse(c, " (a map number from zero is not a change of the map's amplitude)") end
      local sf = dp.surfaces[tonumber(si)].name
      local rate = (c.b - c.a) / (2 * h) / mid
      if not amp[sf] then
        amp[sf] = rate
        targets[#targets + 1] = { kind = "surface.amp", object = sf, comp = 0, weight = rate }
      elseif math.abs(rate - amp[sf]) > 1e-6 * math.abs(amp[sf]) then
        refuse(c, (" (the map's numbers change by different ratios, %.6g and %.6g per unit: not a scaling)")
          :format(amp[sf], rate))
      end
    else
      local t = numeric and target_of(dp, c.path)
      if not t then refuse(c) end
      t.weight = (c.b - c.a) / (2 * h)
      targets[#targets + 1] = t
    end
  end
  return { name = name, nominal = v, pbar = pbar, targets = targets }
end

-- sensitivity.analyze(stage, paths[, opts]) -> result: one run with the
-- sensitivities of every parameter of paths (schema paths); opts as
-- stage:simulate's (integrator, tol_scale, sample_rate, trajectory), and
-- error_control = true: the sensitivities in CVODES' error test (needed
-- where the state rests in a mode the parameters excite: a symmetric nominal
-- design; docs/SENSITIVITY.md).
-- result = {stage, params = {parameter...}, run, signals = {names},
-- gradients = {path = {signal = {group = {mean, std, rms}}}} (SI per SI)}.
-- Raises an input error for a bad parameter, an ARKODE integrator or a
-- sampled servo (named), and the run's error object when it fails.
function M.analyze(stage, paths, opts)
  api.arg("sensitivity.analyze", 1, "stage", stage, STAGE)
  api.arg("sensitivity.analyze", 2, "paths", paths, PATHS)
  api.arg("sensitivity.analyze", 3, "opts", opts, "table", true)
  if #paths == 0 then fail "sensitivity: no parameters (--params p1,p2,...)" end
  local seen, params = {}, {}
  for _, p in ipairs(paths) do
    if seen[p] then fail(("sensitivity: parameter '%s' is given twice"):format(p), p) end
    seen[p] = true
    params[#params + 1] = M.parameter(stage, p)
  end
  return M.analyze_parameters(stage, params, opts)
end

-- sensitivity.analyze_parameters(stage, params[, opts]) -> result: as
-- sensitivity.analyze, for parameters already resolved (sensitivity.parameter,
-- sensitivity.parameter_at: {name, nominal, pbar, targets}). Raises as
-- sensitivity.analyze; a target the kernel cannot move raises "sensitivity
-- parameter 'NAME': ..." (the run's error object).
function M.analyze_parameters(stage, params, opts)
  api.arg("sensitivity.analyze_parameters", 1, "stage", stage, STAGE)
  api.arg("sensitivity.analyze_parameters", 2, "params", params, PARAMS)
  api.arg("sensitivity.analyze_parameters", 3, "opts", opts, "table", true)
  if #params == 0 then fail "sensitivity: no parameters" end
  opts = opts or {}
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  o.error_control = nil
  o.sensitivity = { error_control = opts.error_control and true or nil }
  for i, p in ipairs(params) do o.sensitivity[i] = p end
  local r = run.simulate(stage, o)
  local signals, values = r.core:sensitivity_signals(), {}
  local m = r.core:metrics(signals)
  for _, sig in ipairs(signals) do
    values[sig] = {}
    for _, g in ipairs(M.groups) do
      local st = m[sig][g] or {}
      values[sig][g] = { mean = st.mean, std = st.std, rms = st.rms }
    end
  end
  return { stage = stage.name, params = params, run = r, signals = signals, values = values,
           gradients = r.core:sensitivity_metrics() }
end

-- sensitivity.arrows(result[, threshold]) -> {param = {signal = {group =
-- symbol}}}: the trend-table reading of the rms gradients (nanostage.trend's
-- symbols, direction "magnitude decreasing" as the studies' tables): the
-- linearized change of the rms over one scale pbar of the parameter against
-- threshold (default 10 %) of its value: "—" below, else "↓" when the rms
-- grows with the parameter (it falls as the offset's magnitude decreases,
-- for a positive nominal) and "↑" when it shrinks
function M.arrows(result, threshold)
  api.arg("sensitivity.arrows", 1, "result", result, RESULT)
  api.arg("sensitivity.arrows", 2, "threshold", threshold, "number", true)
  threshold = threshold or 0.10
  local out = {}
  for _, p in ipairs(result.params) do
    out[p.name] = {}
    local dir = p.nominal < 0 and -1 or 1 -- the magnitude grows with p above zero
    for _, sig in ipairs(result.signals) do
      out[p.name][sig] = {}
      for _, g in ipairs(M.groups) do
        local grad = (((result.gradients[p.name] or {})[sig] or {})[g] or {}).rms
        local v = result.values[sig][g].rms
        local a = "—"
        local change = grad and math.abs(grad * p.pbar)
        if change and v and change >= threshold * math.abs(v) and change >= 1e-11 then
          a = grad * dir > 0 and "↓" or "↑"
        end
        out[p.name][sig][g] = a
      end
    end
  end
  return out
end

-- the display unit of a parameter path's value: mm for lengths, else SI
local function param_unit(stage, path)
  local fields, entry = stage.template.params, nil
  for part in path:gmatch "[^.]+" do
    entry = fields and fields[part]
    fields = entry and entry.fields
  end
  local kind = entry and entry[1]
  if kind == "length" then return 1e-3, "mm" end
  if kind == "mass" then return 1, "kg" end
  return 1, "SI"
end

-- the rows of the result: one per (parameter, signal, group, stat), values
-- in SI per SI and in display units (nm or nrad per mm, kg, ...)
function M.rows(result, stage)
  api.arg("sensitivity.rows", 1, "result", result, RESULT)
  api.arg("sensitivity.rows", 2, "stage", stage, STAGE)
  local out = {}
  for _, p in ipairs(result.params) do
    local ps, pu = param_unit(stage, p.name)
    for _, sig in ipairs(result.signals) do
      local ss, su = analysis.unit(sig)
      for _, g in ipairs(M.groups) do
        for _, st in ipairs(M.stats) do
          local v = ((result.gradients[p.name] or {})[sig] or {})[g]
          v = v and v[st]
          out[#out + 1] = { param = p.name, signal = sig, group = g, stat = st, si = v,
                            value = v and v * ss * ps, unit = su .. "/" .. pu }
        end
      end
    end
  end
  return out
end

-- s padded to w characters (UTF-8: θ, arrows)
local function pad(s, w) return s .. (" "):rep(math.max(0, w - (utf8.len(s) or #s))) end

-- a signed size in three digits, "·" for none
local function num(v) return v and ("%+.3g"):format(v) or "·" end

-- sensitivity.table(result, stage) -> the text table ("Table 1 in one run"):
-- per parameter and signal, the gradients of PE mean, PE std and of the rms
-- of Sca, Scw, St, in the signal's display unit per the parameter's
function M.table(result, stage)
  api.arg("sensitivity.table", 1, "result", result, RESULT)
  api.arg("sensitivity.table", 2, "stage", stage, STAGE)
  local lines = {}
  local cols = { { "PE", "mean" }, { "PE", "std" }, { "Sca", "rms" }, { "Scw", "rms" }, { "St", "rms" } }
  for _, p in ipairs(result.params) do
    local ps, pu = param_unit(stage, p.name)
    lines[#lines + 1] = ("∂/∂ %s (nominal %g %s), per %s:"):format(p.name, p.nominal / ps, pu, pu)
    local head = ("  %-8s"):format("signal")
    for _, c in ipairs(cols) do head = head .. ("%12s"):format(c[1] .. " " .. c[2]) end
    lines[#lines + 1] = head
    for _, sig in ipairs(result.signals) do
      local ss, su = analysis.unit(sig)
      local line = "  " .. pad(analysis.label(sig), 8)
      for _, c in ipairs(cols) do
        local g = ((result.gradients[p.name] or {})[sig] or {})[c[1]]
        local v = g and g[c[2]]
        line = line .. ("%12s"):format(num(v and v * ss * ps))
      end
      lines[#lines + 1] = line .. "  " .. su
    end
  end
  -- the trend-table reading (nanostage.trend's symbols, magnitude decreasing)
  local arrows = M.arrows(result)
  lines[#lines + 1] = "trends (rms of Sca Scw St PE as |parameter| decreases; — : < 10 % over one scale):"
  local head = ("  %-22s"):format("")
  for _, sig in ipairs(result.signals) do head = head .. pad(analysis.label(sig), 8) end
  lines[#lines + 1] = head
  for _, p in ipairs(result.params) do
    local line = ("  %-22s"):format(p.name)
    for _, sig in ipairs(result.signals) do
      local cell = {}
      for _, g in ipairs(M.groups) do cell[#cell + 1] = arrows[p.name][sig][g] end
      line = line .. pad(table.concat(cell), 8)
    end
    lines[#lines + 1] = line
  end
  return table.concat(lines, "\n")
end

-- sensitivity.write(result, stage, dir) -> the files written:
-- DIR/sensitivity.json (parameters, their targets, the gradients in SI) and
-- DIR/sensitivity.csv (one row per parameter, signal, group, statistic)
function M.write(result, stage, dir)
  api.arg("sensitivity.write", 1, "result", result, RESULT)
  api.arg("sensitivity.write", 2, "stage", stage, STAGE)
  api.arg("sensitivity.write", 3, "dir", dir, "string")
  local ok, e = core.fs_mkdir_p(dir)
  if not ok then errors.raise { kind = "io", msg = e, what = dir } end
  local rows = M.rows(result, stage)
  local csv = { "parameter,signal,group,stat,gradient_si,gradient,unit" }
  for _, r in ipairs(rows) do
    csv[#csv + 1] = ("%s,%s,%s,%s,%s,%s,%s"):format(r.param, r.signal, r.group, r.stat,
      r.si and core.format_number(r.si) or "", r.value and core.format_number(r.value) or "", r.unit)
  end
  local doc = { format = "nanostage-sensitivity/1", stage = result.stage, params = result.params,
                signals = result.signals, values = result.values, gradients = result.gradients,
                trends = M.arrows(result), stats = type(result.run) == "table" and result.run:stats() or nil }
  local files = { dir .. "/sensitivity.json", dir .. "/sensitivity.csv" }
  for i, text in ipairs { json.encode(doc, true) .. "\n", table.concat(csv, "\n") .. "\n" } do
    local okw, ew = core.fs_write_atomic(files[i], text)
    if not okw then errors.raise { kind = "io", msg = ew, what = files[i] } end
  end
  return files
end

return M
