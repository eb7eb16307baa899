-- Bearing curves: load-gap points from CSV or from the lumped orifice model,
-- Richards fits of them, stiffness and rated operating points (docs/MODEL.md §2.1).
--   local bearings = require "nanostage.bearings"
--   local b, fit = bearings.from_orifice({ diameter = "40 mm", orifice_diameter = "0.1 mm",
--                                          feed_radius = "2 mm", supply = "5 bar" },
--                                        { h_min = "3 um", h_max = "15 um", n = 25 })
local core = require "nanostage.core"
local api = require "nanostage.api"

local NUMBERS = api.list_of("a list of numbers", "number")

local M = {}

-- a number in SI, or a quantity string converted to unit; raises naming key
local function si(v, unit, key)
  if type(v) == "number" then return v end
  if type(v) ~= "string" then error(("%s: expected a number or a quantity in %s, got %s"):format(key, unit, type(v)), 3) end
  local x, err = core.units_to_si(v, unit)
  if not x then error(("%s: %s"):format(key, err), 3) end
  return x
end

-- the orifice description of core.orifice_curve from user parameters
-- (numbers in SI or quantity strings): diameter or pad_radius, feed_radius,
-- orifice_diameter, n_orifice, supply (gauge), ambient, viscosity,
-- temperature, Cd, kappa, R_gas
function M.orifice_params(p)
  api.arg("bearings.orifice_params", 1, "p", p, "table")
  local q = {}
  local units = { pad_radius = "m", feed_radius = "m", orifice_diameter = "m", supply = "Pa", ambient = "Pa",
                  viscosity = "Pa.s", temperature = "K" }
  for k, v in pairs(p) do
    if k == "diameter" then
      q.pad_radius = 0.5 * si(v, "m", "diameter")
    elseif units[k] then
      q[k] = si(v, units[k], k)
    elseif k == "n_orifice" or k == "Cd" or k == "kappa" or k == "R_gas" then
      q[k] = v
    else
      error(("orifice: unknown parameter '%s'"):format(tostring(k)), 2)
    end
  end
  return q
end

-- n gaps evenly spaced in [h_min, h_max] (m)
local function gap_range(r)
  local lo, hi, n = si(r.h_min or "3 um", "m", "h_min"), si(r.h_max or "15 um", "m", "h_max"), r.n or 25
  if not (lo > 0 and hi > lo) then error("gap range: needs 0 < h_min < h_max", 3) end
  if math.type(n) ~= "integer" or n < 5 then error("gap range: n must be an integer >= 5", 3) end
  local h = {}
  for i = 1, n do h[i] = lo + (hi - lo) * (i - 1) / (n - 1) end
  return h
end

-- bearings.from_orifice(params, {h_min=, h_max=, n=}) -> bearing, fit.
-- The lumped orifice model's load curve on the gap range as a table bearing
-- (model = "table", SI numbers, as library.load returns a bearing) that also
-- carries its Richards fit (richards = {a, b, c, d, h_unit}: set
-- model = "richards" to use it) and the model's stiffness (k, N/m, for
-- information); fit is core.fit_richards's result. Raises on bad
-- parameters or a fit that does not converge.
function M.from_orifice(params, range)
  api.arg("bearings.from_orifice", 2, "range", range, "table", true)
  local q = M.orifice_params(params)
  local h = gap_range(range or {})
  local F, K = core.orifice_curve(q, h)
  if not F then error(K, 2) end
  local fit, err = core.fit_richards(h, F, { h_unit = 1e-6 })
  if not fit then error("from_orifice: " .. err, 2) end
  local b = {
    model = "table",
    table = { h = h, F = F },
    k = K,
    richards = { a = fit.a, b = fit.b, c = fit.c, d = fit.d, h_unit = fit.h_unit },
    valid = { h[1], h[#h] },
    damping = 300, h_min = 0.5e-6,
    diameter = 2 * (q.pad_radius or 20e-3),
    supply = q.supply or 5e5,
    source = "lumped orifice model (nanostage.bearings.from_orifice) [D]",
  }
  return b, fit
end

-- bearings.fit(bearing | {h = {...}, F = {...}}, opts) -> fit | nil, message:
-- the Richards fit of a table bearing's points (core.fit_richards)
function M.fit(b, opts)
  api.arg("bearings.fit", 1, "b", b, "table")
  local t = type(b.table) == "table" and b.table or b
  return core.fit_richards(t.h, t.F, opts)
end

-- bearings.read_csv(path) -> h (m), F (N): a "gap_um,load_N" file (header
-- names the units: gap_um or gap_m, load_N); errors name file:line:col
function M.read_csv(path)
  api.arg("bearings.read_csv", 1, "path", path, "string")
  local f, err = io.open(path, "r")
  if not f then error(("read_csv: %s"):format(api.excerpt(err)), 2) end
  local h, F, line, scale = {}, {}, 0, nil
  for l in f:lines() do
    line = line + 1
    l = l:gsub("\r$", "")
    if l:match "^%s*$" or l:match "^%s*#" then goto continue end
    if not scale then
      local gu = l:match "^%s*gap_(%a+)%s*,%s*load_N%s*$"
      local units = { um = 1e-6, mm = 1e-3, m = 1 }
      if not gu or not units[gu] then
        f:close()
        error(("%s:%d:1: expected the header 'gap_um,load_N' (or gap_mm, gap_m)"):format(path, line), 2)
      end
      scale = units[gu]
    else
      local a, comma, c = l:match "^([^,]*)(),(.*)$"
      local x, y = tonumber(a or ""), tonumber(c or "")
      if not a then
        f:close()
        error(("%s:%d:%d: missing cell (expected gap,load)"):format(path, line, #l + 1), 2)
      elseif not x then
        f:close()
        error(("%s:%d:1: not a number: '%s'"):format(path, line, api.excerpt(a)), 2)
      elseif not y then
        f:close()
        error(("%s:%d:%d: %s: '%s'"):format(path, line, comma + 1, c:match "^%s*$" and "missing cell" or "not a number", api.excerpt(c)), 2)
      end
      h[#h + 1], F[#F + 1] = x * scale, y
    end
    ::continue::
  end
  f:close()
  if #h < 2 then error(("%s: no data rows"):format(path), 2) end
  return h, F
end

-- bearings.yaml(name, h, F, opts) -> text, fit: the library YAML of a bearing
-- from measured points (h in m, F in N, gaps increasing): opts.model =
-- "richards" (default: the least-squares fit, its residuals as comments) or
-- "table" (the points themselves, PCHIP between them); opts.source (text),
-- opts.h_unit (m, of the fit). valid is the points' gap range. Raises when
-- the fit does not converge or the points are unusable.
function M.yaml(name, h, F, opts)
  api.arg("bearings.yaml", 2, "h", h, NUMBERS)
  api.arg("bearings.yaml", 3, "F", F, NUMBERS)
  opts = api.arg("bearings.yaml", 4, "opts", opts, "table", true) or {}
  local model = opts.model or "richards"
  if model ~= "richards" and model ~= "table" then
    error(("bearings.yaml: model must be 'richards' or 'table', got '%s'"):format(tostring(model)), 2)
  end
  if type(name) ~= "string" or not name:match "^[%w_.-]+$" then
    error(("bearings.yaml: the name must be letters, digits, '_', '.', '-', got '%s'"):format(tostring(name)), 2)
  end
  local function um(x) return ("%.6g um"):format(x * 1e6) end
  local fit, err = core.fit_richards(h, F, { h_unit = opts.h_unit })
  if model == "richards" and not fit then error("the Richards fit failed: " .. tostring(err), 0) end
  local out = {
    ("# %d load-gap points, %s to %s%s"):format(#h, um(h[1]), um(h[#h]),
      fit and (": Richards fit RMS residual %.4g N, largest %.4g N"):format(fit.rms_residual, fit.max_residual) or ""),
    "kind: bearing", "name: " .. name, ("source: %q"):format(opts.source or "measured points"), "model: " .. model,
  }
  if fit and fit.warning then out[1] = out[1] .. "\n# warning: " .. fit.warning end
  if model == "richards" then
    out[#out + 1] = "richards:"
    out[#out + 1] = ("  a: %.10g N"):format(fit.a)
    for _, k in ipairs { "b", "c", "d" } do out[#out + 1] = ("  %s: %.10g"):format(k, fit[k]) end
    out[#out + 1] = "  h_unit: " .. um(fit.h_unit)
  else
    local hs, Fs = {}, {}
    for i = 1, #h do hs[i], Fs[i] = um(h[i]), ("%.10g N"):format(F[i]) end
    out[#out + 1] = "table:"
    out[#out + 1] = "  h: [" .. table.concat(hs, ", ") .. "]"
    out[#out + 1] = "  F: [" .. table.concat(Fs, ", ") .. "]"
  end
  out[#out + 1] = ("valid: [%s, %s]"):format(um(h[1]), um(h[#h]))
  return table.concat(out, "\n") .. "\n", fit
end

-- air load (N) and stiffness −df/dh (N/m) of a kernel load description
function M.eval(load, h) return core.load_eval(load, h) end

-- the gap where a load description's stiffness is largest, by golden-section
-- search on [h_lo, h_hi] (m) -> gap, stiffness
function M.peak_stiffness(load, h_lo, h_hi)
  api.arg("bearings.peak_stiffness", 2, "h_lo", h_lo, "number")
  api.arg("bearings.peak_stiffness", 3, "h_hi", h_hi, "number")
  local g = (math.sqrt(5) - 1) / 2
  local a, b = h_lo, h_hi
  local function k(h) return select(2, core.load_eval(load, h)) end
  local c, d = b - g * (b - a), a + g * (b - a)
  for _ = 1, 200 do
    if k(c) > k(d) then b = d else a = c end
    c, d = b - g * (b - a), a + g * (b - a)
    if b - a < 1e-15 then break end
  end
  local h = 0.5 * (a + b)
  return h, k(h)
end

-- the gap in [h_lo, h_hi] (m) where the stiffness equals k (N/m), by
-- bisection; the stiffness must cross k once in the interval
function M.gap_for_stiffness(load, k, h_lo, h_hi)
  api.arg("bearings.gap_for_stiffness", 2, "k", k, "number")
  api.arg("bearings.gap_for_stiffness", 3, "h_lo", h_lo, "number")
  api.arg("bearings.gap_for_stiffness", 4, "h_hi", h_hi, "number")
  local function g(h) return select(2, core.load_eval(load, h)) - k end
  local a, b = h_lo, h_hi
  local ga = g(a)
  if ga * g(b) > 0 then error(("no gap in [%g, %g] um has stiffness %g N/um"):format(a * 1e6, b * 1e6, k * 1e-6), 2) end
  for _ = 1, 200 do
    local m = 0.5 * (a + b)
    if (g(m) > 0) == (ga > 0) then a = m else b = m end
    if b - a < 1e-16 then break end
  end
  return 0.5 * (a + b)
end

return M
