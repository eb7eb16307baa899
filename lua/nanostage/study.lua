-- Analysis of runs and the bundled studies: the summary metrics of a run
-- (phase statistics, PE without the static value, MA/MSD over the exposure
-- slit, settling times after each step), and the context a study script gets
-- (quick mode, report directory).
--   local analysis = require "nanostage.study"
--   local m = analysis.metrics(run, { slit = 8e-3 })
--   print(m.e_x.Sca.maxabs, m.e_x.MSD.max, m.e_x.settle[1])
local core = require "nanostage.core"

local M = {}

-- the order of the paper's Fig. 8 and Tables 1-4
M.paper_order = { "e_x", "e_y", "e_thz", "e_z", "e_thx", "e_thy", "e_mx", "e_my", "e_mthz" }
-- the phase groups of the kernel, then the derived ones
M.groups = { "Sca", "Scw", "St", "PE", "SB", "SS", "AL" }
M.derived = { "PE0", "MA", "MSD" }

-- display scale and unit of a signal: nm or nrad
function M.unit(signal)
  if signal:match "th" then return 1e9, "nrad" end
  return 1e9, "nm"
end

-- a readable signal name: e_thz -> e_θz
function M.label(signal) return (signal:gsub("th", "θ")) end

-- the error signals of a run in the paper's order, then any others it has
function M.signals(run)
  local have, out, seen = {}, {}, {}
  local list = run.signals and type(run.signals) == "function" and run:signals() or require("nanostage.run").signals
  for _, s in ipairs(list) do have[s] = true end
  for _, s in ipairs(M.paper_order) do
    if have[s] then out[#out + 1], seen[s] = s, true end
  end
  for _, s in ipairs(list) do
    if not seen[s] and s:match "^e_" then out[#out + 1] = s end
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

-- the scan speed: the median |dx/dt| over the scan_work samples
local function scan_speed(t, x, phase)
  local v = {}
  for i = 2, #t do
    if phase[i] == "scan_work" and phase[i - 1] == "scan_work" then
      v[#v + 1] = math.abs((x[i] - x[i - 1]) / (t[i] - t[i - 1]))
    end
  end
  if #v == 0 then return nil end
  table.sort(v)
  return v[(#v + 1) // 2]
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
  opts = opts or {}
  local is_run = type(src.column) == "function"
  local t = is_run and src:column "t" or src.t
  local phase = is_run and src:column "phase" or src.phase
  if type(t) ~= "table" or type(phase) ~= "table" or #t ~= #phase or #t < 2 then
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
  local fs = (#t - 1) / (t[#t] - t[1])
  local x = is_run and src:column "x" or src.x
  local speed = opts.speed or (x and scan_speed(t, x, phase)) or 0.25
  local window = opts.window or (opts.slit or 8e-3) / speed
  local sw = opts.settle_window or {}
  local wlen, wang = sw.length or 10e-9, sw.angle or 50e-9

  -- the settle window of each step: from its first settle sample to the end of the settle
  local steps = core.metrics_runs(phase, "step")
  local settles = core.metrics_runs(phase, "settle")

  local tables = is_run and src.core:metrics(names) or nil
  local out = { _info = { signals = names, fs = fs, window_s = window, speed = speed,
                          settle_window = { length = wlen, angle = wang } } }
  for _, name in ipairs(names) do
    local xs = is_run and src:column(name) or src.signals[name]
    if type(xs) ~= "table" then error(("analysis.metrics: no signal '%s'"):format(name), 2) end
    local m = tables and tables[name] or core.metrics_table(xs, phase)
    m.PE0 = without_sb(m.PE, m.SB and m.SB.mean)
    local ok, ma, msd = pcall(core.metrics_moving, xs, phase, fs, window)
    if ok then
      m.MA, m.MSD = core.metrics_stats(ma), core.metrics_stats(msd)
    else
      m.MA, m.MSD = { n = 0 }, { n = 0 }
    end
    m.settle = {}
    local w = name:match "th" and wang or wlen
    for k, st in ipairs(steps) do
      local s_end
      for _, r in ipairs(settles) do
        if r[1] == st[2] then s_end = r[2] - 1 end
      end
      local v = false
      if s_end and st[2] <= s_end then v = core.metrics_settling(xs, fs, st[2], w, s_end) or false end
      m.settle[k] = v
    end
    out[name] = m
  end
  return out
end

-- the value of one metric: metric(m, "e_x", "Sca", "maxabs") (nil if absent)
function M.value(m, signal, group, stat)
  local s = m[signal]
  s = s and s[group]
  return s and s[stat]
end

-- ---- the context of a study script ---------------------------------------

-- study.context(id, opts) -> ctx = {id, quick, dir, workers}: from the
-- `nanostage study` command (M.options), or from the script's arguments when
-- run with `nanostage run SCRIPT [--quick] [-o DIR]`
M.options = nil
function M.context(id)
  local ns = require "nanostage"
  local o = M.options or {}
  local quick = o.quick
  if quick == nil then
    quick = false
    for _, a in ipairs(rawget(_G, "arg") or {}) do
      if a == "--quick" then quick = true end
    end
  end
  local dir = o.output or ns.options.output or ("out/studies/" .. id)
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  return { id = id, quick = quick, dir = dir, workers = o.workers, started = core.proc_clock() }
end

-- study.find(root) -> {{id = "S1", n = 1, file = path}, ...}: the scripts
-- examples/studies/s<N>_*.lua, by N
function M.find(root)
  local dir = (root or require("nanostage.template").root()) .. "/examples/studies"
  local out = {}
  for _, f in ipairs(core.fs_list(dir) or {}) do
    local n = f:match "^s(%d+)_.*%.lua$"
    if n then out[#out + 1] = { id = "S" .. n, n = tonumber(n), file = dir .. "/" .. f } end
  end
  table.sort(out, function(a, b) return a.n < b.n end)
  return out
end

return M
