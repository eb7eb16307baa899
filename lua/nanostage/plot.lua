-- Figures of runs and sweeps, drawn with core.plot (PLplot, cairo): the
-- paper's 9-panel error time history with variants overlaid and phases
-- shaded, the difference of two runs in the same layout, load-gap and
-- stiffness curves with the rated point, bar charts of phase metrics across
-- variants, and Bode plots. A signal below the convergence floor (0.01 nm,
-- 0.01 nrad) is not drawn: its panel says "below 0.01 nm (round-off)", or
-- gives its constant value when only its variation is below the floor.
--   local plot = require "nanostage.plot"
--   plot.time_history(result.cases, "out/fig8.png", { title = "Δz_Fx" })
local core = require "nanostage.core"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"

local M = {}

-- the kinds of the arguments (api.arg)
local function nonempty_list(what, want)
  local list = api.list_of(what, want)
  return api.is(what, function(v) return list.test(v) and v[1] ~= nil end)
end
local ITEMS = nonempty_list("a non-empty list of runs or sweep cases", "table")
local PAIR = api.is("a list of two runs or sweep cases", function(v)
  return type(v) == "table" and type(v[1]) == "table" and type(v[2]) == "table"
end)
local WITH_METRICS = nonempty_list("a non-empty list of sweep cases or runs with metrics",
  api.record("a case with metrics", { metrics = "table" }))
local FRF = api.record("a frequency response of model:frf() (a table with freqs and outputs)",
  { freqs = "table", outputs = "table" })
local CURVES = api.list_of("a list of curves {label, load, h = {h_min, h_max}}",
  api.record("a curve", { load = "table", h = "table" }))

-- the phase colours (light fills) and the legend names
M.phase_style = {
  scan_accel = { "#1f77b4", "Sca" }, scan_decel = { "#1f77b4", "Sca" }, scan_work = { "#2ca02c", "Scw" },
  step = { "#ff7f0e", "St" }, settle = { "#9467bd", "PE" },
}

-- the display scale and unit for a signal whose largest magnitude is peak
-- (SI): the finest prefix that keeps it below 1000 — fm … mm, frad … mrad
function M.display_unit(signal, peak)
  api.arg("plot.display_unit", 1, "signal", signal, "string")
  api.arg("plot.display_unit", 2, "peak", peak, "number")
  local base = analysis.si_unit(signal)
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

-- the convergence floor (docs/MODEL.md §5.5): a signal whose whole range is
-- below it is round-off, and its panel says so instead of drawing it
M.FLOOR = 1e-11

-- plot.floor_note(signal, lo, hi) -> the note that replaces the curve of a
-- signal spanning [lo, hi] (SI) whose range is below the floor, or nil when
-- it is drawn: "below 0.01 nm (round-off)" when all of it is, else its value
-- in words ("3.2 µm, varies < 0.01 nm"). The figures and the GUI's plots.
function M.floor_note(signal, lo, hi)
  api.arg("plot.floor_note", 1, "signal", signal, "string")
  api.arg("plot.floor_note", 2, "lo", lo, "number")
  api.arg("plot.floor_note", 3, "hi", hi, "number")
  local _, floor_unit = analysis.unit(signal)
  if math.max(math.abs(lo), math.abs(hi)) < M.FLOOR then return ("below 0.01 %s (round-off)"):format(floor_unit) end
  if hi - lo < M.FLOOR then
    local mid = 0.5 * (lo + hi)
    local scale, unit = M.display_unit(signal, math.abs(mid))
    return ("%.4g %s, varies < 0.01 %s"):format(mid * scale, unit, floor_unit)
  end
end

-- a panel for a signal whose whole range is below the floor: no curve, no
-- y scale, the note
local function roundoff_panel(label, signal, xlim, shade, xlabel)
  return { ylabel = label, xlabel = xlabel, ylim = { -1, 1 }, xlim = xlim, yticks = false,
           shade = shade, note = M.floor_note(signal, 0, 0), legend = "none" }
end

-- a panel for a signal that sits still within the floor about a value that is
-- not round-off: the value in words, no curve
local function constant_panel(label, signal, lo, hi, xlim, shade, xlabel)
  local p = roundoff_panel(label, signal, xlim, shade, xlabel)
  p.note = M.floor_note(signal, lo, hi)
  return p
end

-- how to show values spanning [lo, hi] (SI): scale, unit and an offset (SI)
-- subtracted from them, with its text for the axis label. A signal that sits
-- far from zero (|mid| > 5 × range) is shown about its rounded middle, so its
-- ticks resolve the variation instead of repeating the offset.
function M.display(signal, lo, hi)
  api.arg("plot.display", 1, "signal", signal, "string")
  api.arg("plot.display", 2, "lo", lo, "number")
  api.arg("plot.display", 3, "hi", hi, "number")
  local peak, range = math.max(math.abs(lo), math.abs(hi)), hi - lo
  local mid = 0.5 * (lo + hi)
  if range > 0 and math.abs(mid) > 5 * range then
    local scale, unit = M.display_unit(signal, range)
    local oscale, ounit = M.display_unit(signal, math.abs(mid))
    local off = math.floor(mid * scale + 0.5) / scale
    return scale, unit, off, (" %s %.6g %s"):format(off < 0 and "+" or "−", math.abs(off) * oscale, ounit)
  end
  local scale, unit = M.display_unit(signal, peak)
  return scale, unit, 0, ""
end

-- plot.figure(spec) -> file: core.plot with the error raised as one message
function M.figure(spec)
  api.arg("plot.figure", 1, "spec", spec, "table")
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
  api.arg("plot.time_history", 1, "items", items, ITEMS)
  api.arg("plot.time_history", 2, "file", file, "string")
  opts = api.arg("plot.time_history", 3, "opts", opts, "table", true) or {}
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
    local peak, lo, hi = 0, math.huge, -math.huge
    for _, it in ipairs(items) do
      local _, v = series_of(it, s, opts.xlim)
      for j = 1, #v do peak, lo, hi = math.max(peak, math.abs(v[j])), math.min(lo, v[j]), math.max(hi, v[j]) end
    end
    local xlabel = (k > #have - cols) and "t [s]" or nil
    if peak < M.FLOOR then
      local t = series_of(items[1], s, opts.xlim)
      panels[k] = roundoff_panel(analysis.label(s), s, opts.xlim or { t[1], t[#t] }, shades(phases_of(items[1]), k == 1), xlabel)
    elseif hi - lo < M.FLOOR then
      local t = series_of(items[1], s, opts.xlim)
      panels[k] = constant_panel(analysis.label(s), s, lo, hi, opts.xlim or { t[1], t[#t] },
        shades(phases_of(items[1]), k == 1), xlabel)
    else
      local scale, unit, off, otext = M.display(s, lo, hi)
      local lines = {}
      for i, it in ipairs(items) do
        local t, v = series_of(it, s, opts.xlim)
        local y = {}
        for j = 1, #v do y[j] = (v[j] - off) * scale end
        lines[#lines + 1] = { x = t, y = y, color = opts.colors and opts.colors[i] or i, width = 1.2,
                              label = (opts.labels and opts.labels[i]) or it.label or it.name }
      end
      panels[k] = { ylabel = analysis.label(s) .. otext .. " [" .. unit .. "]", xlabel = xlabel, lines = lines,
                    shade = shades(phases_of(items[1]), k == 1), xlim = opts.xlim, legend = "none" }
    end
  end
  return M.figure { file = file, title = opts.title, rows = rows, cols = cols, width = opts.width or 1800,
                    height = opts.height or (rows * 360 + 140), panels = panels, legend = "bottom" }
end

-- plot.difference({a, b}, file, opts) -> file: the difference a − b of two runs
-- on the same trajectory, one panel per error signal in the Fig. 8 layout, the
-- phases shaded; a and b carry extra.samples (study.samples). A difference
-- whose whole range is below the convergence floor is not drawn. opts: title,
-- signals, xlim.
function M.difference(items, file, opts)
  api.arg("plot.difference", 1, "items", items, PAIR)
  api.arg("plot.difference", 2, "file", file, "string")
  opts = api.arg("plot.difference", 3, "opts", opts, "table", true) or {}
  local a, b = items[1], items[2]
  local sa, sb = type(a.extra) == "table" and a.extra.samples, type(b.extra) == "table" and b.extra.samples
  if not (type(sa) == "table" and type(sb) == "table" and type(sa.t) == "table" and type(sb.t) == "table") then error("plot.difference: both cases need extra.samples (study.samples in the sweep's extract)", 2) end
  if #sa.t ~= #sb.t then error("plot.difference: the two runs have different sample times", 2) end
  local have = {}
  for _, s in ipairs(opts.signals or analysis.paper_order) do
    if sa[s] and sb[s] then have[#have + 1] = s end
  end
  local cols = 3
  local rows = (#have + cols - 1) // cols
  local xlim = opts.xlim or { sa.t[1], sa.t[#sa.t] }
  local panels = {}
  for k, s in ipairs(have) do
    local t, d, peak, lo, hi = {}, {}, 0, math.huge, -math.huge
    for i = 1, #sa.t do
      if sa.t[i] >= xlim[1] and sa.t[i] <= xlim[2] then
        t[#t + 1], d[#d + 1] = sa.t[i], sa[s][i] - sb[s][i]
        peak, lo, hi = math.max(peak, math.abs(d[#d])), math.min(lo, d[#d]), math.max(hi, d[#d])
      end
    end
    local xlabel = (k > #have - cols) and "t [s]" or nil
    if peak < M.FLOOR then
      panels[k] = roundoff_panel("Δ" .. analysis.label(s), s, xlim, shades(sa.phases, k == 1), xlabel)
    elseif hi - lo < M.FLOOR then
      panels[k] = constant_panel("Δ" .. analysis.label(s), s, lo, hi, xlim, shades(sa.phases, k == 1), xlabel)
    else
      local scale, unit, off, otext = M.display(s, lo, hi)
      for i = 1, #d do d[i] = (d[i] - off) * scale end
      panels[k] = { ylabel = "Δ" .. analysis.label(s) .. otext .. " [" .. unit .. "]", xlabel = xlabel, xlim = xlim,
                    lines = { { x = t, y = d, color = 1, width = 1.0, label = (a.label or "a") .. " − " .. (b.label or "b") } },
                    shade = shades(sa.phases, k == 1), legend = "none" }
    end
  end
  return M.figure { file = file, title = opts.title, rows = rows, cols = cols, width = opts.width or 1800,
                    height = opts.height or (rows * 360 + 140), panels = panels, legend = "bottom" }
end

-- plot.bars(items, file, opts) -> file: for each signal a panel with the
-- phase groups as categories and one bar per variant. opts: groups (default
-- Sca Scw St PE SB), stat (per group or one name; default maxabs), signals,
-- title, labels.
function M.bars(items, file, opts)
  api.arg("plot.bars", 1, "items", items, WITH_METRICS)
  api.arg("plot.bars", 2, "file", file, "string")
  opts = api.arg("plot.bars", 3, "opts", opts, "table", true) or {}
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
    if peak < M.FLOOR then
      local _, unit = analysis.unit(s)
      panels[k] = { title = analysis.label(s), ylabel = (opts.ylabel or "max|e|"), xlim = { 0, 1 }, ylim = { 0, 1 },
                    xticks = false, yticks = false, note = ("below 0.01 %s (round-off)"):format(unit), legend = "none" }
      goto next_signal
    end
    do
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
                  bars = { categories = groups, series = series }, legend = "none" }
    end
    ::next_signal::
  end
  local rows = (#panels + 2) // 3
  return M.figure { file = file, title = opts.title, rows = rows, cols = 3, width = opts.width or 1800,
                    height = opts.height or (rows * 380 + 140), panels = panels, legend = "bottom" }
end

-- plot.bode(r, file, opts) -> file: a frequency response (nanostage.modes:
-- r.freqs, r[output].magnitude, .phase, r.outputs, r.units) as magnitude over
-- log frequency (log-log) above phase; opts: outputs (default all), title
-- An output whose |H| stays below BODE_FLOOR (m/N or rad/N: under 0.01 nm or
-- nrad for 100 N) is round-off, and one more than 10 decades under the largest
-- |H| does not fit the axis: both are named, not drawn.
local BODE_FLOOR = 1e-13
function M.bode(r, file, opts)
  api.arg("plot.bode", 1, "r", r, FRF)
  api.arg("plot.bode", 2, "file", file, "string")
  opts = api.arg("plot.bode", 3, "opts", opts, "table", true) or {}
  local outputs = opts.outputs or r.outputs
  local top = 0
  for _, o in ipairs(outputs) do
    for _, v in ipairs(r[o].magnitude) do top = math.max(top, v) end
  end
  local mag, ph, quiet = {}, {}, {}
  for i, o in ipairs(outputs) do
    local f, m, p, peak = {}, {}, {}, 0
    for k, fk in ipairs(r.freqs) do
      if fk > 0 then
        local v = r[o].magnitude[k]
        f[#f + 1], p[#p + 1], peak = fk, r[o].phase[k], math.max(peak, v)
        m[#m + 1] = v >= 1e-10 * top and v or false
      end
    end
    if peak < math.max(BODE_FLOOR, 1e-10 * top) then
      quiet[#quiet + 1] = analysis.label(o)
    else
      local unit = r.units and r.units[i]
      local label = analysis.label(o) .. (unit and (" [" .. unit .. "]") or "")
      mag[#mag + 1] = { x = f, y = m, color = i, width = 1.6, label = label }
      ph[#ph + 1] = { x = f, y = p, color = i, width = 1.2, label = label }
    end
  end
  local note = #quiet > 0 and ("not drawn (|H| below 1e-13 per N, round-off, or 10 decades under the largest): "
    .. table.concat(quiet, ", ")) or nil
  return M.figure { file = file, title = opts.title, rows = 2, cols = 1, width = opts.width or 1400,
                    height = opts.height or 1100, legend = "bottom", panels = {
    { ylabel = "|H| [m/N, rad/N]", lines = mag, xlog = true, ylog = true, legend = "none", title = note,
      ylim = top > 0 and { 1e-10 * top, top * 3 } or nil },
    { xlabel = "f [Hz]", ylabel = "phase [deg]", lines = ph, xlog = true, ylim = { -190, 190 }, legend = "none" },
  } }
end

-- plot.bearing_curves(curves, file, opts) -> file: load-gap (N over µm) and
-- stiffness (N/µm over µm) side by side. curves = {{label, load = kernel
-- load description, h = {h_min, h_max} (m), rated = gap (m), points = {h =
-- {...}, F = {...}} (measured, optional)}}.
function M.bearing_curves(curves, file, opts)
  api.arg("plot.bearing_curves", 1, "curves", curves, CURVES)
  api.arg("plot.bearing_curves", 2, "file", file, "string")
  opts = api.arg("plot.bearing_curves", 3, "opts", opts, "table", true) or {}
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
                                label = ("rated %.2f µm: %.1f N, %.1f N/µm"):format(c.rated * 1e6, f, k * 1e-6) }
      marks_k[#marks_k + 1] = { x = c.rated * 1e6, y = k * 1e-6, color = i }
    end
  end
  -- the legend (panel 1's: curves, points, rated points) in a band below both panels, off the data
  return M.figure { file = file, title = opts.title, rows = 1, cols = 2, width = opts.width or 1600,
                    height = opts.height or 760, legend = "bottom", panels = {
    { title = "load-gap", xlabel = "gap h [µm]", ylabel = "air load f [N]", lines = lf, marks = marks_f, xlim = xlim,
      legend = "none" },
    { title = "stiffness", xlabel = "gap h [µm]", ylabel = "stiffness k = -df/dh [N/µm]", lines = lk,
      marks = marks_k, xlim = xlim, legend = "none" },
  } }
end

return M
