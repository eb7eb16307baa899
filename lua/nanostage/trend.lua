-- Trend tables (docs/MODEL.md §6; the paper's Tables 1-4): for a parameter swept
-- in a stated direction, whether each error signal's phase metric rises (↑),
-- falls (↓) or has no substantial effect (—).
--
-- Rules, for the metric values y_1 … y_n in the stated direction:
--   scale = max |y_i|; range = max y − min y; net = y_n − y_1.
--   —   range < threshold · scale (default 10 %), or scale below the floor
--       (default 0.01 nm and 0.01 nrad, the convergence limit of docs/MODEL.md §5).
--   ↑/↓ monotone: no step against the net direction larger than
--       threshold · scale, and |net| ≥ threshold · scale.
--   ↑*/↓* non-monotone with a substantial net change: the sign of the net
--       change, flagged; the extremum is inside the range.
--   ↕   non-monotone with no substantial net change (a minimum or maximum
--       inside the range, e.g. "Sca minimal near Δx_bsv ≈ 10 mm").
-- Directions: "increasing", "decreasing" (the value), "magnitude decreasing",
-- "magnitude increasing" (|value|; the metric at ±v is averaged).
--   local trend = require "nanostage.trend"
--   local t = trend.table(result, { { name = "Δz_Fx", path = "drive.x.dz", direction = "magnitude decreasing" } })
--   print(trend.markdown(t))
local analysis = require "nanostage.analysis"
local schema = require "nanostage.schema"
local api = require "nanostage.api"

-- the kinds of the arguments (api.arg)
local CASES = api.record("a sweep result (a table with cases)", { cases = "table" })
local ROWS = api.list_of("a list of rows {name, path, direction, ...}", "table")
local TREND = api.record("a trend table of trend.table (a table with signals, groups and rows)",
  { signals = "table", groups = "table", rows = "table" })
local ROW = api.record("a row of a trend table (a table with cells)", { cells = "table" })

local M = {}

M.default_groups = { "Sca", "Scw", "St", "PE", "SB" }
-- the statistic each group's trend is read from: the error's magnitude
M.default_stat = { Sca = "maxabs", Scw = "maxabs", St = "maxabs", PE = "maxabs", PE0 = "maxabs", SB = "maxabs",
                   SS = "maxabs", AL = "maxabs", MA = "maxabs", MSD = "max" }

-- trend.classify(ys, opts) -> symbol, info: ys in the stated direction;
-- opts.threshold (0.10), opts.floor (absolute, default 0)
function M.classify(ys, opts)
  api.arg("trend.classify", 1, "ys", ys, api.list_of("a list of numbers", "number"))
  opts = api.arg("trend.classify", 2, "opts", opts, "table", true) or {}
  local thr, floor = opts.threshold or 0.10, opts.floor or 0
  local n = #ys
  if n < 2 then return "—", { reason = "fewer than two values" } end
  local lo, hi, scale = math.huge, -math.huge, 0
  for _, y in ipairs(ys) do
    lo, hi, scale = math.min(lo, y), math.max(hi, y), math.max(scale, math.abs(y))
  end
  local net = ys[n] - ys[1]
  local info = { net = net, range = hi - lo, scale = scale, rel = scale > 0 and net / scale or 0 }
  if scale <= floor or hi - lo < thr * scale then return "—", info end
  local tol = thr * scale
  local sgn = net >= 0 and 1 or -1
  local against = 0
  for i = 2, n do against = math.max(against, -sgn * (ys[i] - ys[i - 1])) end
  info.monotone = against <= tol
  if math.abs(net) >= tol then
    if info.monotone then return sgn > 0 and "↑" or "↓", info end
    return (sgn > 0 and "↑" or "↓") .. "*", info
  end
  return "↕", info
end

M.directions = { "increasing", "decreasing", "magnitude increasing", "magnitude decreasing" }

-- trend.check_direction(direction, who, level): raises (naming who) unless
-- direction is one of M.directions, with a suggestion for a near miss
function M.check_direction(direction, who, level)
  for _, d in ipairs(M.directions) do if direction == d then return direction end end
  local s = type(direction) == "string" and schema.suggest(direction, M.directions)
  error(("%s: unknown direction %s (expected %s)%s"):format(api.excerpt(who), type(direction) == "string"
    and ("'" .. direction:sub(1, 80) .. "'") or tostring(direction), table.concat(M.directions, ", "),
    s and (" — did you mean '%s'?"):format(s) or ""), level or 2)
end

-- the metric values of the cases of a sweep ordered in a direction:
-- returns ys and the parameter values in that order
-- (the parameter's SI value as the sweep recorded it, or value(case))
function M.ordered(cases, path, direction, get, value)
  api.arg("trend.ordered", 1, "cases", cases, api.list_of("a list of sweep cases", "table"))
  M.check_direction(direction, "trend.ordered", 3)
  api.arg("trend.ordered", 4, "get", get, "function")
  api.arg("trend.ordered", 5, "value", value, "function", true)
  local pts = {}
  for _, c in ipairs(cases) do
    local v
    if value then v = value(c)
    else v = (c.si and c.si[path]) or c.values[path] end
    if type(v) ~= "number" then v = nil end
    local y = get(c)
    if v and y then pts[#pts + 1] = { v = v, y = y } end
  end
  local mag = direction:match "magnitude"
  if mag then
    local by = {}
    for _, p in ipairs(pts) do
      local k = math.abs(p.v)
      by[k] = by[k] or { v = k, sum = 0, n = 0 }
      by[k].sum, by[k].n = by[k].sum + p.y, by[k].n + 1
    end
    pts = {}
    for _, b in pairs(by) do pts[#pts + 1] = { v = b.v, y = b.sum / b.n } end
  end
  local inc = direction:match "increasing"
  table.sort(pts, function(a, b) if inc then return a.v < b.v end return a.v > b.v end)
  local ys, vs = {}, {}
  for i, p in ipairs(pts) do ys[i], vs[i] = p.y, p.v end
  return ys, vs
end

-- trend.table(result | {cases = ...}, rows, opts) -> table: rows = {{name =
-- "Δz_Fx", path = "drive.x.dz", direction = "magnitude decreasing", cases =
-- (optional subset), value = (optional function(case) -> the number to order
-- by, e.g. a rated stiffness)}, ...}; opts: signals (default the paper's order, those
-- present), groups (default Sca Scw St PE SB), stat (per group), threshold,
-- floor = {length = 1e-11 m, angle = 1e-11 rad}. Result: {signals, groups, rows = {{name,
-- direction, cells = {signal = {group = {symbol, info, ys, vs}}}}}}
function M.table(result, rows, opts)
  api.arg("trend.table", 1, "result", result, CASES)
  api.arg("trend.table", 2, "rows", rows, ROWS)
  opts = api.arg("trend.table", 3, "opts", opts, "table", true) or {}
  local groups = opts.groups or M.default_groups
  local stat = setmetatable(opts.stat or {}, { __index = M.default_stat })
  local floor = opts.floor or {}
  local first = (rows[1] and rows[1].cases or result.cases)[1]
  if not first then error("trend.table: the sweep has no cases", 2) end
  local present = {}
  for _, s in ipairs(first.metrics._info.signals) do present[s] = true end
  local signals = opts.signals
  if not signals then
    signals = {}
    for _, s in ipairs(analysis.paper_order) do if present[s] then signals[#signals + 1] = s end end
  end
  local out = { signals = signals, groups = groups, threshold = opts.threshold or 0.10, rows = {} }
  for _, r in ipairs(rows) do
    local cases = r.cases or result.cases
    local row = { name = r.name or r.path, path = r.path, direction = r.direction or "increasing", cells = {} }
    M.check_direction(row.direction, ("trend.table: row '%s'"):format(tostring(row.name)), 3)
    for _, s in ipairs(signals) do
      row.cells[s] = {}
      local fl = analysis.is_angle(s) and (floor.angle or 1e-11) or (floor.length or 1e-11)
      for _, g in ipairs(groups) do
        local ys, vs = M.ordered(cases, r.path, row.direction, function(c)
          return analysis.value(c.metrics, s, g, stat[g])
        end, r.value)
        local sym, info = M.classify(ys, { threshold = out.threshold, floor = fl })
        row.cells[s][g] = { symbol = sym, info = info, ys = ys, vs = vs }
      end
    end
    out.rows[#out.rows + 1] = row
  end
  return out
end

-- the text of one cell: "Sca↑ Scw↓" (groups without effect left out)
function M.cell(t, row, signal)
  api.arg("trend.cell", 1, "t", t, TREND)
  api.arg("trend.cell", 2, "row", row, ROW)
  local parts = {}
  for _, g in ipairs(t.groups) do
    local c = row.cells[signal][g]
    if c.symbol ~= "—" then parts[#parts + 1] = g .. c.symbol end
  end
  return table.concat(parts, " ")
end

local function arrow_of(direction) return direction:match "decreasing" and "↓" or "↑" end
local function esc(s) return (s:gsub("|", "\\|")) end

-- trend.markdown(t, [title]) -> the table like the paper's Tables 1-4 (the
-- row label carries the direction: "Δz_Fx ↓ (magnitude)")
function M.markdown(t, title)
  api.arg("trend.markdown", 1, "t", t, TREND)
  api.arg("trend.markdown", 2, "title", title, "string", true)
  local head = { "| " .. esc(title or "parameter") .. " |" }
  local sep = { "|---|" }
  for _, s in ipairs(t.signals) do
    head[#head + 1] = " " .. analysis.label(s) .. " |"
    sep[#sep + 1] = "---|"
  end
  local lines = { table.concat(head), table.concat(sep) }
  for _, row in ipairs(t.rows) do
    local l = { ("| %s %s%s |"):format(esc(row.name), arrow_of(row.direction),
                                       row.direction:match "magnitude" and " (magnitude)" or "") }
    for _, s in ipairs(t.signals) do l[#l + 1] = " " .. M.cell(t, row, s) .. " |" end
    lines[#lines + 1] = table.concat(l)
  end
  return table.concat(lines, "\n")
end

-- trend.csv(t) -> one line per parameter, signal and group: symbol, net
-- relative change, and the metric values in the stated direction
function M.csv(t)
  api.arg("trend.csv", 1, "t", t, TREND)
  local lines = { "parameter,direction,signal,group,symbol,relative_change,values_in_direction,parameter_values" }
  for _, row in ipairs(t.rows) do
    for _, s in ipairs(t.signals) do
      for _, g in ipairs(t.groups) do
        local c = row.cells[s][g]
        local ys, vs = {}, {}
        for i, y in ipairs(c.ys) do ys[i] = ("%.6g"):format(y) end
        for i, v in ipairs(c.vs) do vs[i] = ("%.6g"):format(v) end
        lines[#lines + 1] = ('"%s",%s,%s,%s,%s,%.4f,"%s","%s"'):format(row.name, row.direction, s, g, c.symbol,
          c.info.rel or 0, table.concat(ys, " "), table.concat(vs, " "))
      end
    end
  end
  return table.concat(lines, "\n") .. "\n"
end

return M
