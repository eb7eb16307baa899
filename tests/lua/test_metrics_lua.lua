-- Phase metrics from Lua on synthetic signals against hand-computed values:
-- group statistics, PE without SB, MA/MSD (trapezoidal window), settling
-- time, phase runs, and bad input.
local core = require "nanostage.core"
local analysis = require "nanostage.study"
local check = require "check"

-- 1 rest, 4 scan_accel, 10 scan_work, 2 scan_decel, 3 step, 5 settle, 2 rest at 1 Hz
local phase, x = {}, {}
local function add(p, vals) for _, v in ipairs(vals) do phase[#phase + 1], x[#x + 1] = p, v end end
add("rest", { 0.5 })
add("scan_accel", { 1, 2, 3, 4 })
add("scan_work", { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 })
add("scan_decel", { -1, -1 })
add("step", { 2, -6, 2 })
add("settle", { 5, 3, 0.5, 0.2, 0.1 })
add("rest", { 0, 0 })
local t = {}
for i = 1, #x do t[i] = i - 1 end

local tab = core.metrics_table(x, phase)
-- Sca = {1, 2, 3, 4, -1, -1}: mean 8/6, rms sqrt(32/6), population std sqrt(32/6 - (8/6)^2)
check.near(tab.Sca.min, -1, 0, "Sca min")
check.near(tab.Sca.max, 4, 0, "Sca max")
check.near(tab.Sca.maxabs, 4, 0, "Sca max|.|")
check.near(tab.Sca.p2p, 5, 0, "Sca p2p")
check.near(tab.Sca.mean, 8 / 6, 1e-15, "Sca mean")
check.near(tab.Sca.rms, math.sqrt(32 / 6), 1e-15, "Sca rms")
check.near(tab.Sca.std, math.sqrt(32 / 6 - (8 / 6) ^ 2), 1e-14, "Sca std")
check.ok(tab.Sca.n == 6, "Sca n")
-- St = {2, -6, 2}: max|.| 6, mean -2/3
check.near(tab.St.maxabs, 6, 0, "St max|.|")
check.near(tab.St.mean, -2 / 3, 1e-15, "St mean")
-- SB is sample 1; SS = accel + work + decel + step (19 samples); AL all 27
check.near(tab.SB.mean, 0.5, 0, "SB value")
check.ok(tab.SS.n == 19 and tab.AL.n == 27, "SS and AL counts")
check.near(tab.PE.mean, 8.8 / 5, 1e-15, "PE mean")

-- analysis.metrics on the same data: window 2 s at 1 Hz → m = 1 (3 samples, trapezoid)
local m = analysis.metrics({ t = t, phase = phase, signals = { e_x = x } },
  { window = 2, settle_window = { length = 1 } })
local e = m.e_x
-- PE0 = PE − SB: settle {4.5, 2.5, 0, -0.3, -0.4}
check.near(e.PE0.mean, 8.8 / 5 - 0.5, 1e-15, "PE0 mean")
check.near(e.PE0.max, 4.5, 1e-15, "PE0 max")
check.near(e.PE0.min, -0.4, 1e-15, "PE0 min")
check.near(e.PE0.maxabs, 4.5, 1e-15, "PE0 max|.|")
check.near(e.PE0.std, e.PE.std, 0, "PE0 std = PE std")
-- on a linear ramp MA(i) = x(i) for the 8 interior scan_work samples (2..9),
-- MSD = sqrt((1/2)(1/2·1 + 0 + 1/2·1)) = sqrt(1/2)
check.ok(e.MA.n == 8, "MA defined on the interior of scan_work only: " .. e.MA.n)
check.near(e.MA.min, 2, 1e-14, "MA min")
check.near(e.MA.max, 9, 1e-14, "MA max")
check.near(e.MA.mean, 5.5, 1e-14, "MA mean")
check.near(e.MSD.max, math.sqrt(0.5), 1e-14, "MSD of a ramp")
check.near(e.MSD.min, math.sqrt(0.5), 1e-14, "MSD constant")
-- settling into |x| ≤ 1 after the step: settle samples 5, 3, 0.5, ... → 2 s after the step's end
check.near(e.settle[1], 2, 0, "settling time")
check.ok(#e.settle == 1, "one step")

-- MA/MSD of a sine over whole periods: MA = 0, MSD = amplitude/sqrt(2)
do
  local tt, ph, s = {}, {}, {}
  local fs, f = 1000, 25 -- 40 samples a period; a 80 ms window (two periods, even sample count)
  for i = 1, 1000 do
    tt[i], ph[i], s[i] = (i - 1) / fs, "scan_work", 3 * math.sin(2 * math.pi * f * (i - 1) / fs)
  end
  local ma, msd = core.metrics_moving(s, ph, fs, 0.08)
  local sm = core.metrics_stats(ma)
  local sd = core.metrics_stats(msd)
  check.ok(sm.n == 1000 - 80, "MA samples: " .. sm.n)
  check.near(sm.maxabs, 0, 1e-12, "MA of a sine over whole periods")
  check.near(sd.mean, 3 / math.sqrt(2), 1e-9, "MSD of a sine = A/sqrt 2")
end

-- the slit window: 8 mm at the measured scan speed (x advancing 0.25 m/s → 32 ms)
do
  local tt, ph, xx, ex = {}, {}, {}, {}
  for i = 1, 2000 do
    tt[i], ph[i], xx[i], ex[i] = (i - 1) / 1e4, i == 1 and "rest" or "scan_work", 0.25 * (i - 1) / 1e4, 0
  end
  local mm = analysis.metrics({ t = tt, phase = ph, x = xx, signals = { e_x = ex } })
  check.near(mm._info.speed, 0.25, 1e-9, "scan speed from x")
  check.near(mm._info.window_s, 0.032, 1e-9, "slit window 8 mm / 250 mm/s")
end

-- phase runs: 1-based first sample and the first sample after
local runs = core.metrics_runs(phase, "rest")
check.ok(#runs == 2 and runs[1][1] == 1 and runs[1][2] == 2 and runs[2][1] == 26 and runs[2][2] == 28, "rest runs")
local st = core.metrics_runs(phase, "step")
check.ok(#st == 1 and st[1][1] == 18 and st[1][2] == 21, "step run")

-- a settling signal that never settles, and one settled from the start
check.ok(core.metrics_settling({ 5, 5, 5 }, 1, 1, 1) == nil, "never settles → nil")
check.near(core.metrics_settling({ 0.1, 0.1 }, 10, 1, 1), 0, 0, "settled from the start")

-- bad input: clear messages, no crash
check.raises({ "expected 3 phase names" }, core.metrics_table, { 1, 2, 3 }, { "rest" })
check.raises({ "unknown phase 'walk'" }, core.metrics_table, { 1 }, { "walk" })
check.raises({ "sample 2 is not a number" }, core.metrics_table, { 1, "x" }, { "rest", "rest" })
check.raises({ "metrics_moving" }, core.metrics_moving, { 1, 2 }, { "scan_work", "scan_work" }, 0, 1)
check.raises({ "start sample out of range" }, core.metrics_settling, { 1, 2 }, 1, 5, 1)
check.raises({ "bad argument #1" }, core.metrics_stats, "no")
check.raises({ "expected a run" }, analysis.metrics, { t = { 1 }, phase = {} })

check.done "test_metrics_lua"
