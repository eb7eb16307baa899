-- Trend-table logic on synthetic sweeps: rising, falling, flat, non-monotone
-- (with and without a net change), magnitude directions, the threshold, and
-- the Markdown/CSV rendering of the paper's Tables 1-4.
local trend = require "nanostage.trend"
local check = require "check"

local function sym(ys, o) return (trend.classify(ys, o)) end
check.ok(sym { 1, 2, 3, 4 } == "↑", "rising")
check.ok(sym { 4, 3, 2, 1 } == "↓", "falling")
check.ok(sym { 1, 1.02, 0.99, 1.01 } == "—", "flat: range 3 % < 10 %")
check.ok(sym({ 1, 1.02, 0.99, 1.01 }, { threshold = 0.01 }) == "↕", "the same with a 1 % threshold: non-monotone")
check.ok(sym { 1, 3, 1.05 } == "↕", "a maximum inside, no net change")
check.ok(sym { 1, 4, 2 } == "↑*", "non-monotone with a net rise: flagged")
check.ok(sym { 3, 0.5, 1 } == "↓*", "non-monotone with a net fall")
check.ok(sym { 1, 1.5, 1.45, 2 } == "↑", "a dip within the threshold stays monotone")
check.ok(sym({ 1e-15, 3e-15 }, { floor = 1e-12 }) == "—", "below the floor: numerically zero")
check.ok(sym { 5 } == "—", "one value")
local _, info = trend.classify { 2, 1 }
check.near(info.rel, -0.5, 1e-15, "relative net change")

-- a synthetic sweep result: offsets −10 … 10 mm; e_x Sca grows with |offset|,
-- e_x St falls with the signed offset, e_y flat, e_thz non-monotone
local cases = {}
for _, v in ipairs { -0.01, -0.005, 0, 0.005, 0.01 } do
  local a = math.abs(v)
  local function st(val) return { maxabs = val, max = val } end
  cases[#cases + 1] = { values = { ["p.dx"] = v }, si = { ["p.dx"] = v }, metrics = {
    _info = { signals = { "e_x", "e_y", "e_thz" } },
    e_x = { Sca = st(1e-6 * (1 + 100 * a)), Scw = st(1e-7), St = st(1e-7 * (2 - 100 * v)), PE = st(1e-9), SB = st(0) },
    e_y = { Sca = st(1e-8), Scw = st(1e-8), St = st(1e-8), PE = st(1e-8), SB = st(0) },
    e_thz = { Sca = st(1e-7 * (1 + (200 * a - 1) ^ 2)), Scw = st(1e-7), St = st(1e-7), PE = st(1e-7), SB = st(0) },
  } }
end
local t = trend.table({ cases = cases }, {
  { name = "|Δx|", path = "p.dx", direction = "magnitude decreasing" },
  { name = "Δx", path = "p.dx", direction = "increasing" },
})
check.ok(#t.signals == 3 and t.signals[1] == "e_x" and t.signals[3] == "e_thz", "signals in the paper's order")
local r1, r2 = t.rows[1], t.rows[2]
check.ok(r1.cells.e_x.Sca.symbol == "↓", "Sca falls as |offset| decreases")
check.ok(#r1.cells.e_x.Sca.ys == 3, "±v averaged: 3 magnitudes")
check.ok(r1.cells.e_x.St.symbol == "—", "St averaged over ±v is flat")
check.ok(r2.cells.e_x.St.symbol == "↓", "St falls with the signed offset")
check.ok(r1.cells.e_y.Sca.symbol == "—", "flat signal")
check.ok(r1.cells.e_thz.Sca.symbol == "↕", "a minimum inside: " .. r1.cells.e_thz.Sca.symbol)
check.ok(trend.cell(t, r1, "e_x") == "Sca↓", "cell text: " .. trend.cell(t, r1, "e_x"))
check.ok(trend.cell(t, r1, "e_y") == "", "empty cell when nothing changes")
local md = trend.markdown(t, "offset")
check.ok(md:find("| offset | e_x | e_y | e_θz |", 1, true), "markdown header:\n" .. md)
check.ok(md:find("| \\|Δx\\| ↓ (magnitude) | Sca↓ |", 1, true), "markdown row:\n" .. md)
local csv = trend.csv(t)
check.ok(csv:find('"Δx",increasing,e_x,St,↓,', 1, true), "CSV row")
check.ok(select(2, csv:gsub("\n", "")) == 1 + 2 * 3 * 5, "CSV: one line per parameter, signal and group")

check.raises({ "no cases" }, trend.table, { cases = {} }, {})
check.done "test_trend"
