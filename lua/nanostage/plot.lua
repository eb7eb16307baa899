-- Figures of runs and sweeps, drawn with core.plot (PLplot, cairo): the
-- paper's 9-panel error time history with variants overlaid and phases
-- shaded, load-gap and stiffness curves with the rated point, and bar charts
-- of phase metrics across variants. Errors are plotted in nm and nrad.
--   local plot = require "nanostage.plot"
--   plot.time_history(result.cases, "out/fig8.png", { title = "Δz_Fx" })
local core = require "nanostage.core"
local analysis = require "nanostage.study"

local M = {}

-- the phase colours (light fills) and the legend names
M.phase_style = {
  scan_accel = { "#1f77b4", "Sca" }, scan_decel = { "#1f77b4", "Sca" }, scan_work = { "#2ca02c", "Scw" },
  step = { "#ff7f0e", "St" }, settle = { "#9467bd", "PE" },
}

-- the display scale and unit for a signal whose largest magnitude is peak
-- (SI): the finest prefix that keeps it below 1000 — fm … mm, frad … mrad
function M.display_unit(signal, peak)
  local base = signal:match "th" and "rad" or "m"
  local ladder = { { 1e15, "f" }, { 1e12, "p" }, { 1e9, "n" }, { 1e6, "µ" }, { 1e3, "m" } }
  local pick = ladder[3]
  if peak > 0 then
    pick = ladder[#ladder]
    for _, l in ipairs(ladder) do
      if peak * l[1] < 1000 then pick = l break end
    end
  end
  return pick[1], pick[2] .. base
end

-- plot.figure(spec) -> file: core.plot with the error raised as one message
function M.figure(spec)
  local ok, err = core.plot(spec)
  if not ok then error(err, 0) end
  return spec.file
end

-- the shaded phase intervals of a series' phase list, labelled once
local function shades(phases, label)
  local out, seen = {}, {}
  for _, p in ipairs(phases or {}) do
    local st = M.phase_style[p[1]]
    if st then
      local name = st[2]
      out[#out + 1] = { x0 = p[2], x1 = p[3], color = st[1] .. "22", label = (label and not seen[name]) and name or nil }
      seen[name] = true
    end
  end
  return out
end

-- the cases' series (from sweep results with opts.series) or runs, within xlim if given
local function series_of(item, name, xlim)
  local t, v
  if item.series then
    local s = item.series[name]
    t, v = s and s.t, s and s.v
  elseif type(item.column) == "function" then
    t, v = require("nanostage.sweep").envelope(item:column "t", item:column(name), 1500)
  end
  if t and xlim then
    local tt, vv = {}, {}
    for i = 1, #t do
      if t[i] >= xlim[1] and t[i] <= xlim[2] then tt[#tt + 1], vv[#vv + 1] = t[i], v[i] end
    end
    t, v = tt, vv
  end
  return t, v
end

local function phases_of(item)
  if item.series then return item.series.phases end
  if type(item.column) == "function" then
    return require("nanostage.sweep").phase_intervals(item:column "t", item:column "phase")
  end
end

-- plot.time_history(items, file, opts) -> file: one panel per error signal
-- in the paper's Fig. 8 layout (e_x, e_y, e_θz / e_z, e_θx, e_θy / e_mx,
-- e_my, e_mθz; the rows of signals the run has), each variant a line, the
-- phases shaded. items: sweep cases kept with opts.series, or runs (label =
-- item.label or item.name). opts: title, signals, xlim = {t0, t1}, colors,
-- width, height, labels (one per item).
function M.time_history(items, file, opts)
  opts = opts or {}
  local have = {}
  for _, s in ipairs(opts.signals or analysis.paper_order) do
    local t = series_of(items[1], s)
    if t then have[#have + 1] = s end
  end
  if #have == 0 then error("plot.time_history: the items carry no error series (run the sweep with series = true)", 2) end
  local cols = 3
  local rows = (#have + cols - 1) // cols
  local panels = {}
  for k, s in ipairs(have) do
    local peak = 0
    for _, it in ipairs(items) do
      local _, v = series_of(it, s, opts.xlim)
      for j = 1, #v do peak = math.max(peak, math.abs(v[j])) end
    end
    local scale, unit = M.display_unit(s, peak)
    local lines = {}
    for i, it in ipairs(items) do
      local t, v = series_of(it, s, opts.xlim)
      local y = {}
      for j = 1, #v do y[j] = v[j] * scale end
      lines[#lines + 1] = { x = t, y = y, color = opts.colors and opts.colors[i] or i, width = 1.2,
                            label = (opts.labels and opts.labels[i]) or it.label or it.name }
    end
    panels[k] = { ylabel = analysis.label(s) .. " [" .. unit .. "]",
                  xlabel = (k > #have - cols) and "t [s]" or nil, lines = lines,
                  shade = shades(phases_of(items[1]), k == 1), xlim = opts.xlim, legend = "none" }
  end
  return M.figure { file = file, title = opts.title, rows = rows, cols = cols, width = opts.width or 1800,
                    height = opts.height or (rows * 360 + 140), panels = panels, legend = "bottom" }
end

-- plot.bars(items, file, opts) -> file: for each signal a panel with the
-- phase groups as categories and one bar per variant. opts: groups (default
-- Sca Scw St PE SB), stat (per group or one name; default maxabs), signals,
-- title, labels.
function M.bars(items, file, opts)
  opts = opts or {}
  local groups = opts.groups or { "Sca", "Scw", "St", "PE", "PE0", "SB" }
  local first = items[1].metrics
  local signals = {}
  for _, s in ipairs(opts.signals or analysis.paper_order) do
    if first[s] then signals[#signals + 1] = s end
  end
  local panels = {}
  for k, s in ipairs(signals) do
    local peak = 0
    for _, it in ipairs(items) do
      for _, g in ipairs(groups) do
        local stat = type(opts.stat) == "table" and (opts.stat[g] or "maxabs") or opts.stat or "maxabs"
        peak = math.max(peak, math.abs(analysis.value(it.metrics, s, g, stat) or 0))
      end
    end
    local scale, unit = M.display_unit(s, peak)
    local series = {}
    for i, it in ipairs(items) do
      local vals = {}
      for j, g in ipairs(groups) do
        local stat = type(opts.stat) == "table" and (opts.stat[g] or "maxabs") or opts.stat or "maxabs"
        local v = analysis.value(it.metrics, s, g, stat)
        vals[j] = v and v * scale or false
      end
      series[i] = { label = (opts.labels and opts.labels[i]) or it.label, values = vals, color = i }
    end
    panels[k] = { title = analysis.label(s), ylabel = (opts.ylabel or "max|e|") .. " [" .. unit .. "]",
                  bars = { categories = groups, series = series }, legend = k == 1 and "top right" or "none" }
  end
  local rows = (#panels + 2) // 3
  return M.figure { file = file, title = opts.title, rows = rows, cols = 3, width = opts.width or 1800,
                    height = opts.height or (rows * 380 + 80), panels = panels }
end

-- plot.bearing_curves(curves, file, opts) -> file: load-gap (N over µm) and
-- stiffness (N/µm over µm) side by side. curves = {{label, load = kernel
-- load description, h = {h_min, h_max} (m), rated = gap (m), points = {h =
-- {...}, F = {...}} (measured, optional)}}.
function M.bearing_curves(curves, file, opts)
  opts = opts or {}
  local lf, lk, marks_f, marks_k = {}, {}, {}, {}
  local h0, h1 = math.huge, -math.huge
  for _, c in ipairs(curves) do h0, h1 = math.min(h0, c.h[1]), math.max(h1, c.h[2]) end
  local xlim = { (h0 - 0.03 * (h1 - h0)) * 1e6, (h1 + 0.03 * (h1 - h0)) * 1e6 }
  for i, c in ipairs(curves) do
    local x, F, K = {}, {}, {}
    local n = 200
    for j = 0, n do
      local h = c.h[1] + (c.h[2] - c.h[1]) * j / n
      local f, k = core.load_eval(c.load, h)
      x[#x + 1], F[#F + 1], K[#K + 1] = h * 1e6, f, k * 1e-6
    end
    lf[#lf + 1] = { x = x, y = F, label = c.label, color = i, width = 2, style = c.style }
    lk[#lk + 1] = { x = x, y = K, label = c.label, color = i, width = 2, style = c.style }
    if c.points then
      local px, py = {}, {}
      for j, h in ipairs(c.points.h) do px[j], py[j] = h * 1e6, c.points.F[j] end
      lf[#lf + 1] = { x = px, y = py, label = c.points.label or (c.label .. " data"), color = i, symbol = 4 }
    end
    if c.rated then
      local f, k = core.load_eval(c.load, c.rated)
      marks_f[#marks_f + 1] = { x = c.rated * 1e6, y = f, color = i,
                                label = ("rated %.2f µm, %.1f N"):format(c.rated * 1e6, f) }
      marks_k[#marks_k + 1] = { x = c.rated * 1e6, y = k * 1e-6, color = i,
                                label = ("rated %.2f µm, %.1f N/µm"):format(c.rated * 1e6, k * 1e-6) }
    end
  end
  return M.figure { file = file, title = opts.title, rows = 1, cols = 2, width = opts.width or 1600,
                    height = opts.height or 650, panels = {
    { title = "load-gap", xlabel = "gap h [µm]", ylabel = "air load f [N]", lines = lf, marks = marks_f, xlim = xlim },
    { title = "stiffness", xlabel = "gap h [µm]", ylabel = "stiffness k = -df/dh [N/µm]", lines = lk,
      marks = marks_k, xlim = xlim },
  } }
end

return M
