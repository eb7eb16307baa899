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
