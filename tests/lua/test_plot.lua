-- Figures: core.plot writes PNG and SVG (files replaced atomically), the
-- nanostage.plot builders on synthetic items, and clear errors for bad specs.
local core = require "nanostage.core"
local plot = require "nanostage.plot"
local check = require "check"

local dir = check.tmpdir "plot"
local x, y = {}, {}
for i = 1, 500 do x[i], y[i] = i / 100, math.sin(i / 20) end
y[250] = false -- a break in the line
local spec = { file = dir .. "/a.png", title = "t", rows = 1, cols = 2, panels = {
  { title = "lines", xlabel = "t [s]", ylabel = "e [nm]", lines = { { x = x, y = y, label = "sin", color = "#d62728" } },
    shade = { { x0 = 1, x1 = 2, label = "St" } }, marks = { { x = 2, y = 0.5, label = "rated" } } },
  { bars = { categories = { "Sca", "St" }, series = { { label = "a", values = { 1, -2 } }, { values = { 2, false } } } } },
} }
check.ok(core.plot(spec) == true, "PNG drawn")
local f = assert(io.open(dir .. "/a.png", "rb"))
check.ok(f:read(8) == "\137PNG\r\n\26\n", "PNG signature")
f:close()
spec.file = dir .. "/a.svg"
check.ok(core.plot(spec) == true, "SVG drawn")
f = assert(io.open(dir .. "/a.svg"))
check.ok(f:read "a":find("<svg", 1, true), "SVG content")
f:close()
check.ok(#core.fs_list(dir) == 2, "no temporary files left")

-- builders: time history from sweep-like items, bars, bearing curves
local function item(label, k)
  local t, v = {}, {}
  for i = 1, 300 do t[i], v[i] = i / 100, k * 1e-9 * math.sin(i / 10) end
  local st = { maxabs = k * 1e-9 }
  return { label = label, series = { phases = { { "scan_work", 0, 1 }, { "step", 1, 2 }, { "settle", 2, 3 } },
    e_x = { t = t, v = v }, e_thz = { t = t, v = v } },
    metrics = { _info = { signals = { "e_x", "e_thz" } }, e_x = { Sca = st, St = st }, e_thz = { Sca = st, St = st } } }
end
local items = { item("a", 1), item("b", 2) }
check.ok(plot.time_history(items, dir .. "/th.png", { title = "history" }) == dir .. "/th.png", "time history")
check.ok(plot.bars(items, dir .. "/bars.svg", { groups = { "Sca", "St" } }), "bars")
local load = { kind = "richards", a = 212.7, b = -6.723, c = -1.085, d = 5.384, h_unit = 1e-6 }
check.ok(plot.bearing_curves({ { label = "5 bar", load = load, h = { 3e-6, 15e-6 }, rated = 7.4e-6 } }, dir .. "/b.png"),
  "bearing curves")
local s, u = plot.display_unit("e_x", 1.5e-6)
check.ok(s == 1e6 and u == "µm", "1.5 µm shown in µm")
s, u = plot.display_unit("e_thz", 400e-9)
check.ok(s == 1e9 and u == "nrad", "400 nrad shown in nrad")

-- round-off is not drawn (docs/MODEL.md §5.5): the panels of the specs the builders hand to core.plot
local real_figure, last = plot.figure, nil
plot.figure = function(sp) last = sp; return real_figure(sp) end
local tiny = item("tiny", 1e-4)                             -- 0.1 fm: round-off
local offset = item("offset", 0)
offset.series.e_x, offset.series.e_thz = { t = offset.series.e_x.t, v = {} }, { t = offset.series.e_x.t, v = {} }
for i = 1, #offset.series.e_x.t do
  offset.series.e_x.v[i] = 14.5e-9 + 1e-13 * math.sin(i)
  offset.series.e_thz.v[i] = -200e-9 + 5e-9 * math.sin(i / 10)
end
plot.time_history({ tiny }, dir .. "/tiny.png")
check.ok(last.panels[1].lines == nil and last.panels[1].note == "below 0.01 nm (round-off)", "fm signal: no curve, the note")
check.ok(last.panels[2].note == "below 0.01 nrad (round-off)" and last.panels[2].yticks == false, "an angle's note, no y scale")
plot.time_history({ offset }, dir .. "/offset.png")
check.ok(last.panels[1].lines == nil and last.panels[1].note == "14.5 nm, varies < 0.01 nm", "a still signal: its value, no curve: " .. tostring(last.panels[1].note))
check.ok(last.panels[2].ylabel == "e_θz + 200 nrad [nrad]" and #last.panels[2].lines == 1, "drawn about its offset")
local y1 = last.panels[2].lines[1].y
local hi = -math.huge
for _, v in ipairs(y1) do hi = math.max(hi, v) end
check.near(hi, 5, 0.01, "the variation at its own scale (5 nrad)")
plot.bars({ tiny }, dir .. "/tinybars.png", { groups = { "Sca", "St" } })
check.ok(last.panels[1].bars == nil and last.panels[1].note and last.legend == "bottom", "bars: round-off not drawn, legend below")
-- the difference of two runs, sample by sample
local function sampled(k)
  local smp = { t = {}, phases = { { "scan_work", 0, 3 } }, e_x = {} }
  for i = 1, 300 do smp.t[i], smp.e_x[i] = i / 100, k * 1e-9 * math.sin(i / 10) end
  return { label = "k" .. k, extra = { samples = smp } }
end
plot.difference({ sampled(3), sampled(1) }, dir .. "/diff.png")
check.ok(last.panels[1].ylabel == "Δe_x [nm]", "difference panel")
local dmax = 0
for _, v in ipairs(last.panels[1].lines[1].y) do dmax = math.max(dmax, math.abs(v)) end
check.near(dmax, 2, 0.01, "3 nm − 1 nm sine: 2 nm")
plot.difference({ sampled(1), sampled(1) }, dir .. "/diff0.png")
check.ok(last.panels[1].note == "below 0.01 nm (round-off)", "equal runs: no curve")
-- Bode: log axes; an output at round-off named, not drawn
local fr = { freqs = { 1, 10, 100, 1000 }, outputs = { "e_x", "e_z" }, units = { "m/N", "m/N" },
  e_x = { magnitude = { 1e-3, 1e-5, 1e-7, 1e-9 }, phase = { 180, 180, 90, 0 } },
  e_z = { magnitude = { 1e-40, 1e-40, 1e-40, 1e-40 }, phase = { 0, 0, 0, 0 } } }
check.ok(plot.bode(fr, dir .. "/bode.png", { title = "bode" }) == dir .. "/bode.png", "Bode PNG drawn")
check.ok(last.panels[1].xlog and last.panels[1].ylog and #last.panels[1].lines == 1
  and last.panels[1].title:find("e_z", 1, true), "Bode: log-log, e_z named not drawn")
plot.figure = real_figure
check.raises({ "a logarithmic axis needs positive limits" }, core.plot,
  { file = dir .. "/a.png", panels = { { xlog = true, xlim = { 0, 10 }, lines = { { x = { 1, 2 }, y = { 1, 2 } } } } } })

-- bad specs: one clear message each
check.raises({ "must end in .png, .svg or .pdf" }, core.plot, { file = dir .. "/a.jpg", panels = { {} } })
check.raises({ "'panels' must be a non-empty array" }, core.plot, { file = dir .. "/a.png" })
check.raises({ "3 panels do not fit a 1 x 2 grid" }, core.plot, { file = dir .. "/a.png", cols = 2, panels = { {}, {}, {} } })
check.raises({ "x has 2 values but y has 1" }, core.plot, { file = dir .. "/a.png", panels = { { lines = { { x = { 1, 2 }, y = { 1 } } } } } })
check.raises({ "'color' must be" }, core.plot, { file = dir .. "/a.png", panels = { { lines = { { x = { 1 }, y = { 1 }, color = "red" } } } } })
check.raises({ "'xlim' must be {lo, hi}" }, core.plot, { file = dir .. "/a.png", panels = { { xlim = { 2, 1 } } } })
check.raises({ "bars.series[1] has 1 values for 2 categories" }, core.plot,
  { file = dir .. "/a.png", panels = { { bars = { categories = { "a", "b" }, series = { { values = { 1 } } } } } } })
check.raises({ "'y'[2] is not a number" }, core.plot, { file = dir .. "/a.png", panels = { { lines = { { x = { 1, 2 }, y = { 1, "q" } } } } } })
check.raises({ "bad argument #1" }, core.plot, "a.png")
local ok, err = core.plot { file = dir .. "/no/such/dir/a.png", panels = { {} } }
check.ok(ok == nil and err:find("cannot write", 1, true), "unwritable file: nil, message")
check.raises({ "the items carry no error series" }, plot.time_history, { { label = "x" } }, dir .. "/x.png")

for _, n in ipairs(core.fs_list(dir)) do os.remove(dir .. "/" .. n) end
os.remove(dir)
check.done "test_plot"
