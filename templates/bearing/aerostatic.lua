-- Aerostatic bearing pad: its load model (Richards, constant stiffness or a
-- measured table), squeeze damping and touch-down limit; the schema of the
-- library kind `bearing`, and the rated operating point and constant
-- equivalent used by the topology templates (docs/MODEL.md §2.1).
local core = require "nanostage.core.laws"

local T = {
  name = "aerostatic",
  component = "bearing",
  doc = "Aerostatic bearing pad: load-gap model, squeeze damping, touch-down gap.",
  params = {
    model = { "enum", values = { "richards", "linear", "table" }, default = "richards",
              doc = "load model f_air(h)" },
    richards = { "table", optional = true, doc = "f = a/(1 + exp(b - c h/h_unit))^(1/d)", fields = {
      a = { "force", required = true, range = { 0 }, open = true, doc = "asymptotic load" },
      b = { "number", required = true, doc = "shape coefficient" },
      c = { "number", required = true, range = { hi = 0 }, open = "hi",
            doc = "gap coefficient per h_unit (< 0: the load falls as the gap grows)" },
      d = { "number", required = true, range = { 0 }, open = true, doc = "asymmetry exponent" },
      h_unit = { "length", default = "1 um", range = { 0 }, open = true, doc = "gap unit of the fit" },
    } },
    linear = { "table", optional = true, doc = "f = f0 + k0 (hr - h)", fields = {
      f0 = { "force", required = true, doc = "load at the rated gap" },
      k0 = { "stiffness", required = true, range = { 0 }, open = true, doc = "constant stiffness" },
      hr = { "length", required = true, range = { 0 }, open = true, doc = "rated gap" },
    } },
    table = { "table", optional = true, doc = "measured load-gap points, PCHIP between them", fields = {
      h = { "list", of = { "length" }, required = true, doc = "gaps, increasing" },
      F = { "list", of = { "force" }, required = true, doc = "loads at those gaps" },
    } },
    damping = { "damping", default = "300 N.s/m", range = { 0 }, doc = "squeeze-film damping per pad" },
    h_min = { "length", default = "0.5 um", range = { 0 }, doc = "touch-down gap" },
    valid = { "list", of = { "length" }, n = 2, optional = true, doc = "gap range the model is valid in" },
    diameter = { "length", optional = true, doc = "pad diameter (information)" },
    supply = { "pressure", optional = true, doc = "supply pressure, gauge (information)" },
  },
}

local TABLE_MAX = 64 -- NS_TABLE_MAX (kernel/include/ns_elements.h)

-- what one field's schema cannot say (library.register_kind): the model's
-- table present, a measured table's points, the valid range's order.
-- Returns {path, message} pairs.
function T.check(b)
  local out = {}
  local function bad(path, msg) out[#out + 1] = { path, msg } end
  if not b[b.model] then
    local given = {}
    for _, m in ipairs { "richards", "linear", "table" } do if b[m] then given[#given + 1] = m end end
    bad({ "model" }, #given == 0
      and ("no load model: model '%s'%s needs a '%s' table; give model: richards, linear or table with its table")
          :format(b.model, b.model == "richards" and " (the default when model is absent)" or "", b.model)
      or ("model '%s' needs a '%s' table (the file has '%s': did you mean model: %s?)"):format(b.model, b.model,
           table.concat(given, "', '"), given[1]))
  end
  local t = b.model == "table" and b.table
  if t then
    if #t.h ~= #t.F then
      bad({ "table", "F" }, ("%d loads for %d gaps: h and F must have the same length"):format(#t.F, #t.h))
    end
    if #t.h < 2 or #t.h > TABLE_MAX then
      bad({ "table", "h" }, ("%d points; a load table needs 2 to %d"):format(#t.h, TABLE_MAX))
    end
    for i = 2, #t.h do
      if not (t.h[i] > t.h[i - 1]) then
        bad({ "table", "h", i }, ("gaps must increase strictly: point %d (%.4g um) after %.4g um"):format(i,
          t.h[i] * 1e6, t.h[i - 1] * 1e6))
        break
      end
    end
    if #t.h > 0 and not (t.h[1] > 0) then bad({ "table", "h", 1 }, "gaps must be positive") end
  end
  local v = b.valid
  if v and not (v[1] > 0 and v[2] > v[1]) then
    bad({ "valid" }, ("expected [h_lo, h_hi] with 0 < h_lo < h_hi, found [%.4g, %.4g] um"):format(v[1] * 1e6,
      v[2] * 1e6))
  end
  return out
end

-- the kernel load description of a validated bearing (T.check passed)
function T.load(b)
  if b.model == "richards" then
    local r = b.richards
    return { kind = "richards", a = r.a, b = r.b, c = r.c, d = r.d, h_unit = r.h_unit }
  elseif b.model == "linear" then
    return { kind = "linear", f0 = b.linear.f0, k0 = b.linear.k0, hr = b.linear.hr }
  end
  return { kind = "table", h = b.table.h, F = b.table.F }
end

-- refuses a design gap h (m) outside the bearing's valid range; `who` names
-- the pad group
function T.check_gap(b, h, who)
  local v = b.valid
  if v and (h < v[1] or h > v[2]) then
    error(("%s: the design gap %.4g um is outside the bearing's valid range [%.4g, %.4g] um (its 'valid'); "
      .. "change the load, the preload or the bearing"):format(who, h * 1e6, v[1] * 1e6, v[2] * 1e6), 0)
  end
  return h
end

-- air load and stiffness of a load description at gap h
function T.eval(load, h) return core.load_eval(load, h) end

-- the rated gap: where f_air(h) = W (load plus preload at the design gap) on
-- the falling branch, by bisection between h_lo and h_hi (m); `who` names the
-- pad group in the error message
function T.rated_gap(load, W, who, h_lo, h_hi)
  local function g(h) return (T.eval(load, h)) - W end
  local a, b = h_lo or 1e-6, h_hi or 40e-6
  if g(a) < 0 or g(b) > 0 then
    error(("%s: no gap between %.3g and %.3g um carries %.4g N per pad (load plus preload): %s"):format(
      who, a * 1e6, b * 1e6, W, g(a) < 0 and "the bearing is too weak for it" or "the load is too small for it"), 0)
  end
  for _ = 1, 200 do
    local mid = 0.5 * (a + b)
    if g(mid) > 0 then a = mid else b = mid end
    if b - a < 1e-15 then break end
  end
  return 0.5 * (a + b)
end

-- the constant-stiffness equivalent at gap hr: same force and stiffness
function T.equivalent(load, hr)
  local f, k = T.eval(load, hr)
  return { kind = "linear", f0 = f, k0 = k, hr = hr }
end

return T
