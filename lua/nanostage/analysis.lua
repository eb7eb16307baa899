-- The analysis layer: what the numbers of a run mean, below run, sweep, trend
-- and plot (it requires only nanostage.core and the contract checks,
-- nanostage.api, which require nothing). The signal facts (which signals
-- are angles, their display units and labels, the paper's order, the phase
-- groups) and the metrics of a run (phase statistics, PE without the static
-- value, MA/MSD over the exposure slit, settling times after each step), and
-- analyses of runs and sweep cases (spread, decay, explained share).
--   local analysis = require "nanostage.analysis"
--   local m = analysis.metrics(run, { slit = 8e-3 })
--   print(m.e_x.Sca.maxabs, m.e_x.MSD.max, m.e_x.settle[1])
local core = require "nanostage.core"
local api = require "nanostage.api"

local M = {}

-- the kinds of the arguments (api.arg)
local RUN = api.is("a run (an object with run:column)", function(v)
  return type(v) == "table" and type(v.column) == "function"
end)
local NAMES = api.list_of("a list of signal names", "string")
local METRICS = "table" -- a table of analysis.metrics
local HAS_METRICS = api.record("a case with metrics (a table with a metrics table)", { metrics = "table" })
local CASES = api.list_of("a list of cases with metrics", HAS_METRICS)

-- the order of the paper's Fig. 8 and Tables 1-4
M.paper_order = { "e_x", "e_y", "e_thz", "e_z", "e_thx", "e_thy", "e_mx", "e_my", "e_mthz" }
-- the motion errors every model has (a run adds its sensors' columns)
M.motions = { "e_x", "e_y", "e_z", "e_thx", "e_thy", "e_thz" }
-- the phase groups of the kernel (ns_group_name's order), then the derived ones
M.groups = { "Sca", "Scw", "St", "PE", "SB", "SS", "AL" }
M.derived = { "PE0", "MA", "MSD" }

-- whether a signal is an angle (rad): the rotation errors e_th*, the measured
-- rotations m_th*, their measurement errors e_mth* and tracking errors te_th*;
-- every other signal (translations, the sensors' readings) is a length (m)
function M.is_angle(signal)
  api.arg("analysis.is_angle", 1, "signal", signal, "string")
  return signal:match "^e_m?th" ~= nil or signal:match "^m_th" ~= nil or signal:match "^te_th" ~= nil
end

-- the SI unit of a signal: "rad" or "m"
function M.si_unit(signal)
  api.arg("analysis.si_unit", 1, "signal", signal, "string")
  return M.is_angle(signal) and "rad" or "m"
end

-- display scale and unit of a signal: nm or nrad
function M.unit(signal)
  api.arg("analysis.unit", 1, "signal", signal, "string")
  if M.is_angle(signal) then return 1e9, "nrad" end
  return 1e9, "nm"
end

-- a readable signal name: e_thz -> e_θz
function M.label(signal)
  api.arg("analysis.label", 1, "signal", signal, "string")
  return (signal:gsub("th", "θ"))
end

-- the error signals of a run in the paper's order, then any others it has
function M.signals(run)
  api.arg("analysis.signals", 1, "run", run, "table")
  local have, out, seen = {}, {}, {}
  local list = type(run.signals) == "function" and run:signals() or M.motions
  for _, s in ipairs(list) do have[s] = true end
  for _, s in ipairs(M.paper_order) do
    if have[s] then out[#out + 1], seen[s] = s, true end
  end
  for _, s in ipairs(list) do
    if type(s) == "string" and not seen[s] and s:match "^e_" then out[#out + 1] = s end
  end
  return out
end

-- the PE statistics with the static value sb removed
local function without_sb(pe, sb)
  if not pe or not pe.mean or not sb then return nil end
  local lo, hi, mean = pe.min - sb, pe.max - sb, pe.mean - sb
  return { n = pe.n, min = lo, max = hi, mean = mean, std = pe.std, p2p = pe.p2p,
           maxabs = math.max(math.abs(lo), math.abs(hi)), rms = math.sqrt(pe.std ^ 2 + mean ^ 2) }
end

-- analysis.metric_windows(opts, measured_speed) -> window_s, speed, settle
-- length window (m), settle angle window (rad): the windows of
-- analysis.metrics' options (below), with the scan speed measured on the run
-- (nil: none measured)
function M.metric_windows(opts, measured)
  api.arg("analysis.metric_windows", 1, "opts", opts, "table", true)
  api.arg("analysis.metric_windows", 2, "measured", measured, "number", true)
  opts = opts or {}
  local speed = opts.speed or measured or 0.25
  local sw = opts.settle_window or {}
  return opts.window or (opts.slit or 8e-3) / speed, speed, sw.length or 10e-9, sw.angle or 50e-9
end

-- analysis.metrics(run | data, opts) -> {signal = {Sca = stats, ..., AL,
-- PE0 = PE with the SB value removed, MA = stats of the moving average over
-- scan_work, MSD = stats of the moving std, settle = {seconds | false per
-- step}}, _info = {signals, fs, window_s, speed, settle_window}}; stats =
-- {n, min, max, maxabs, p2p, mean, std, rms} in SI (m, rad).
-- data = {t = {...}, phase = {...}, x = {...} (optional), signals = {name =
-- samples}} for synthetic signals. opts: slit (m, default 8 mm), speed (m/s;
-- default the measured scan_work speed of x, else 0.25 m/s), window (s;
-- overrides slit/speed), settle_window = {length = 10e-9 m, angle = 50e-9
-- rad} (|e| must stay inside until the settle phase ends), signals (names).
function M.metrics(src, opts)
  if type(src) ~= "table" then error(("analysis.metrics: expected a run or a table, got %s"):format(type(src)), 2) end
  if opts ~= nil and type(opts) ~= "table" then error(("analysis.metrics: expected a table of options, got %s"):format(type(opts)), 2) end
  opts = opts or {}
  local is_run = type(src.column) == "function"
  -- a run of nanostage.run reads its recording in C (no Lua arrays of its samples)
  local rc = is_run and type(src.core) == "userdata" and src.core or nil
  local n, t1, tn, measured
  local t, phase, x
  if rc then
    n, t1, tn, measured = rc:scan_info()
  else
    t = is_run and src:column "t" or src.t
    phase = is_run and src:column "phase" or src.phase
    if type(t) ~= "table" or type(phase) ~= "table" or #t ~= #phase then n = 0
    else n, t1, tn = #t, t[1], t[#t] end
    x = is_run and src:column "x" or src.x
    if n >= 2 and x then measured = core.metrics_scan_speed(t, x, phase) end
  end
  if n < 2 then
    error("analysis.metrics: expected a run or {t = ..., phase = ..., signals = ...} of equal lengths", 2)
  end
  local names = opts.signals
  if not names then
    if is_run then names = M.signals(src)
    else
      names = {}
      for k in pairs(src.signals or {}) do names[#names + 1] = k end
      table.sort(names)
    end
  end
  local fs = (n - 1) / (tn - t1)
  local window, speed, wlen, wang = M.metric_windows(opts, measured)

  local out = { _info = { signals = names, fs = fs, window_s = window, speed = speed,
                          settle_window = { length = wlen, angle = wang } } }
  for _, name in ipairs(names) do
    local w = M.is_angle(name) and wang or wlen
    local m
    if rc then m = rc:signal_metrics(name, fs, window, w)
    else
      local xs = is_run and src:column(name) or src.signals[name]
      if type(xs) == "table" then m = core.metrics_signal(xs, phase, fs, window, w) end
    end
    if not m then error(("analysis.metrics: no signal '%s'"):format(name), 2) end
    m.PE0 = without_sb(m.PE, m.SB and m.SB.mean)
    out[name] = m
  end
  return out
end

-- the statistics of a phase group's metric (docs/MODEL.md §6)
M.stats = { "n", "min", "max", "maxabs", "p2p", "mean", "std", "rms" }
local is_stat = {}
for _, k in ipairs(M.stats) do is_stat[k] = true end

-- the value of one metric: value(m, "e_x", "Sca", "maxabs") (nil if the run
-- has no such signal or group); an unknown statistic is an error, not a nil
-- that reads as a missing value ("maxabz")
function M.value(m, signal, group, stat)
  api.arg("analysis.value", 1, "m", m, METRICS)
  api.arg("analysis.value", 2, "signal", signal, "string")
  api.arg("analysis.value", 3, "group", group, "string")
  if not is_stat[stat] then
    error(("analysis.value: unknown statistic %s (expected %s)"):format(type(stat) == "string"
      and ("'" .. stat:sub(1, 80) .. "'") or tostring(stat), table.concat(M.stats, ", ")), 2)
  end
  local s = m[signal]
  s = type(s) == "table" and s[group]
  return type(s) == "table" and s[stat] or nil
end

-- ---- analyses of runs and sweep cases ---------------------------------------

-- the relative change (max − min)/max of a metric across cases, min, max;
-- 0 when the metric stays below 1e-11 (0.01 nm or nrad: below convergence)
function M.spread(cases, signal, group, stat)
  api.arg("analysis.spread", 1, "cases", cases, CASES)
  local lo, hi = math.huge, -math.huge
  for _, c in ipairs(cases) do
    local v = M.value(c.metrics, signal, group, stat or "maxabs")
    if v then lo, hi = math.min(lo, v), math.max(hi, v) end
  end
  if hi <= 1e-11 or hi == -math.huge then return 0, lo, hi end
  return (hi - lo) / hi, lo, hi
end

-- the largest |a − b| of the phase peaks (max|e|) of two cases over signals
-- and groups, and the signal where it is (nil when no metric is in both)
function M.largest_difference(a, b, signals, groups)
  api.arg("analysis.largest_difference", 1, "a", a, HAS_METRICS)
  api.arg("analysis.largest_difference", 2, "b", b, HAS_METRICS)
  api.arg("analysis.largest_difference", 3, "signals", signals, NAMES)
  api.arg("analysis.largest_difference", 4, "groups", groups, api.list_of("a list of phase groups", "string"))
  local d, at = 0, nil
  for _, s in ipairs(signals) do
    for _, g in ipairs(groups) do
      local x, y = M.value(a.metrics, s, g, "maxabs"), M.value(b.metrics, s, g, "maxabs")
      if x and y and math.abs(x - y) > d then d, at = math.abs(x - y), s end
    end
  end
  return d, at
end

-- analysis.decay(run, signals) -> {signal = σ}: the envelope decay rate (1/s) of
-- each signal's vibration in the scan's working phases. Each scan_work
-- interval, less its least-squares line, is cut into 8 equal windows; the peak
-- |e − line| of each window against the window's centre time is fitted as
-- log(peak) = c − σ·t (least squares), and σ is the mean over the intervals
-- (> 0: the vibration decays; the larger, the faster). A signal whose windows
-- fall to 0.01 nm / 0.01 nrad (round-off) gets no value.
local DECAY_WINDOWS = 8
function M.decay(run, signals)
  api.arg("analysis.decay", 1, "run", run, RUN)
  api.arg("analysis.decay", 2, "signals", signals, NAMES)
  local t, phase = run:column "t", run:column "phase"
  local out = {}
  for _, name in ipairs(signals) do
    local x = run:column(name)
    local sum, n = 0, 0
    for _, iv in ipairs(core.metrics_runs(phase, "scan_work")) do
      local i0, i1 = iv[1], math.min(iv[2] - 1, #x)
      local m = i1 - i0 + 1
      if m >= 10 * DECAY_WINDOWS then
        -- the line a + b·(t − tm) through the interval
        local tm, xm = 0, 0
        for i = i0, i1 do tm, xm = tm + t[i], xm + x[i] end
        tm, xm = tm / m, xm / m
        local sxy, sxx = 0, 0
        for i = i0, i1 do sxy, sxx = sxy + (t[i] - tm) * (x[i] - xm), sxx + (t[i] - tm) ^ 2 end
        local b = sxx > 0 and sxy / sxx or 0
        local ts, ls, ok = {}, {}, true
        for w = 0, DECAY_WINDOWS - 1 do
          local a0 = i0 + (w * m) // DECAY_WINDOWS
          local a1 = i0 + ((w + 1) * m) // DECAY_WINDOWS - 1
          local p = 0
          for i = a0, a1 do p = math.max(p, math.abs(x[i] - xm - b * (t[i] - tm))) end
          if p <= 1e-11 then ok = false break end
          ts[#ts + 1], ls[#ls + 1] = 0.5 * (t[a0] + t[a1]), math.log(p)
        end
        if ok then
          local k, mt, ml = #ts, 0, 0
          for j = 1, k do mt, ml = mt + ts[j], ml + ls[j] end
          mt, ml = mt / k, ml / k
          local num, den = 0, 0
          for j = 1, k do num, den = num + (ts[j] - mt) * (ls[j] - ml), den + (ts[j] - mt) ^ 2 end
          sum, n = sum + (den > 0 and -num / den or 0), n + 1
        end
      end
    end
    out[name] = n > 0 and sum / n or nil
  end
  return out
end

-- how much of signal `target` of a run the signals `regs` explain (least
-- squares without intercept): {r2 = 1 − residual/total (sums of squares),
-- coef = {...}, corr = {Pearson r of each}}; nil when a signal is missing
function M.explain(run, target, regs)
  api.arg("analysis.explain", 1, "run", run, api.is("a run (an object with run:columns)", function(v)
    return type(v) == "table" and type(v.columns) == "function"
  end))
  api.arg("analysis.explain", 2, "target", target, "string")
  api.arg("analysis.explain", 3, "regs", regs, NAMES)
  local have = {}
  for _, c in ipairs(run:columns()) do have[c] = true end
  if not have[target] then return nil end
  for _, r in ipairs(regs) do if not have[r] then return nil end end
  local y = run:column(target)
  local X = {}
  for i, r in ipairs(regs) do X[i] = run:column(r) end
  local n, k = #y, #regs
  -- normal equations A c = b
  local A, b = {}, {}
  for i = 1, k do
    A[i], b[i] = {}, 0
    for j = 1, k do
      local sum = 0
      for t = 1, n do sum = sum + X[i][t] * X[j][t] end
      A[i][j] = sum
    end
    for t = 1, n do b[i] = b[i] + X[i][t] * y[t] end
  end
  local ok, c = pcall(core.solve, A, b)
  if not ok or not c then return nil end
  local res, tot = 0, 0
  for t = 1, n do
    local f = 0
    for i = 1, k do f = f + c[i] * X[i][t] end
    res, tot = res + (y[t] - f) ^ 2, tot + y[t] ^ 2
  end
  local corr = {}
  for i = 1, k do
    local sxy, sxx = 0, 0
    for t = 1, n do sxy, sxx = sxy + X[i][t] * y[t], sxx + X[i][t] ^ 2 end
    corr[i] = (sxx > 0 and tot > 0) and sxy / math.sqrt(sxx * tot) or 0
  end
  return { r2 = tot > 0 and 1 - res / tot or 0, coef = c, corr = corr }
end

return M
