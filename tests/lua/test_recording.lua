-- What a run records and how its metrics are read: the state only on request
-- (model:simulate's options.state), the run's metrics computed in C on its
-- recording (analysis.metrics, run:settling) equal, bit for bit, those of the
-- same samples handed over as Lua arrays (the data path of analysis.metrics);
-- a streamed run (stage:simulate{stream = dir}) writes the same
-- timeseries.csv byte for byte and a summary.json whose every number agrees
-- with the in-memory run's: exactly for counts, extremes, the moving
-- statistics' inputs, settling times, and within 1e-12 of the signal's
-- magnitude (Welford against two passes) for means, stds and rms.
local ns = require "nanostage"
local analysis = require "nanostage.analysis"
local check = require "check"

local stage = ns.stage "single_axis_reference"
local model = stage:compile()
local eq = assert(model:equilibrium())

-- the state: recorded on request only, the signals the same either way
local lean, full = model:simulate(eq.x), model:simulate(eq.x, nil, { state = true })
assert(lean:ok() and full:ok())
check.raises({ "without its state", "state = true" }, function() return lean:state(1) end)
check.eq(#full:state(1), #eq.x, "the state of a sample has nstate numbers")
for k, v in ipairs(full:state(1)) do check.eq(v, eq.x[k], "sample 0 is the equilibrium state, item " .. k) end
for _, c in ipairs(lean:columns()) do
  if c ~= "phase" then
    local a, b = lean:column(c), full:column(c)
    local same = #a == #b
    for i = 1, #a do same = same and a[i] == b[i] end
    check.ok(same, "column " .. c .. " is the same with and without the state")
  end
end
check.raises({ "options.state must be a boolean" }, function() return model:simulate(eq.x, nil, { state = 1 }) end)

-- analysis.metrics on the run (C, on the recording) against the same samples as arrays
local run = ns.stage("htype_reference"):simulate {}
local data = { t = run:column "t", phase = run:column "phase", x = run:column "x", signals = {} }
local names = analysis.signals(run)
for _, n in ipairs(names) do data.signals[n] = run:column(n) end
local a, b = analysis.metrics(run), analysis.metrics(data, { signals = names })
check.eq(a._info.speed, b._info.speed, "scan speed (median |dx/dt| over scan_work)")
check.eq(a._info.fs, b._info.fs, "sample rate from the times")
check.eq(a._info.window_s, b._info.window_s, "slit window")
local compared = 0
for _, n in ipairs(names) do
  for _, g in ipairs { "Sca", "Scw", "St", "PE", "SB", "SS", "AL", "PE0", "MA", "MSD" } do
    local ga, gb = a[n][g], b[n][g]
    check.eq(ga == nil, gb == nil, ("%s %s present in both"):format(n, g))
    for _, s in ipairs(ga and analysis.stats or {}) do
      check.eq(ga[s], gb[s], ("%s %s %s"):format(n, g, s))
      compared = compared + 1
    end
  end
  check.eq(#a[n].settle, #b[n].settle, n .. ": settle entries")
  for k = 1, #a[n].settle do check.eq(a[n].settle[k], b[n].settle[k], ("%s settle %d"):format(n, k)) end
end
print(("analysis.metrics: %d statistics of %d signals identical on the recording and on arrays"):format(compared, #names))

-- run:settling: a step's settling time is the first sample after which |e| stays
-- inside the window, counted from the step's end (checked by hand here)
local st = run:settling()
local t, ph, ex = run:column "t", run:column "phase", run:column "e_x"
check.ok(#st.steps >= 1, "the reference trajectory has a step")
local j = 1
while ph[j] ~= "step" do j = j + 1 end
while ph[j] == "step" do j = j + 1 end
local k = j
while k <= #t and (ph[k] == "settle" or ph[k] == "rest") do k = k + 1 end
local last
for i = j, k - 1 do if math.abs(ex[i]) > st.window.x then last = i end end
local want = last == k - 1 and false or ((last and last + 1 or j) - j) / 1e4
check.eq(st.steps[1].e_x, want, "e_x settling after the first step")
check.eq(st.steps[1].t_end, t[j], "the step's end")
-- the streamed run against the in-memory one (run:write) of the same stage
local json = ns.json
local read = check.read
local mem_dir, str_dir = ns.output "out/test_recording/memory", ns.output "out/test_recording/stream"
run:write(mem_dir)
local sr = ns.stage("htype_reference"):simulate { stream = str_dir }
check.ok(read(mem_dir .. "/timeseries.csv") == read(str_dir .. "/timeseries.csv"),
  "timeseries.csv of the streamed run is byte-identical to the in-memory run's")
check.ok(require("nanostage.results").verify(str_dir), "the streamed result set verifies (manifest, sizes, SHA-256)")
local A, B = json.decode(read(mem_dir .. "/summary.json")), json.decode(read(str_dir .. "/summary.json"))
local worst, worst_at, exact, close = 0, "", 0, 0
local function scale_of(path)
  local sig = path:match "^metrics%.([^.]+)" or path:match "^slit%.([^.]+)"
  local al = sig and A.metrics[sig] and A.metrics[sig].AL
  return al and al.maxabs or 0
end
local function walk(a, b, path)
  if type(a) == "table" then
    for k, v in pairs(a) do
      if type(b) ~= "table" or b[k] == nil then check.ok(false, "streamed summary lacks " .. path .. "." .. tostring(k))
      else walk(v, b[k], path == "" and tostring(k) or (path .. "." .. tostring(k))) end
    end
  elseif type(a) == "number" and not path:match "wall_s$" then
    if a == b then exact = exact + 1
    else
      local d = math.abs(a - b)
      local tol = 1e-12 * math.max(scale_of(path), math.abs(a)) + 1e-30
      check.ok(d <= tol and not path:match "%.n$" and not path:match "max" and not path:match "min"
        and not path:match "p2p" and not path:match "^settling", ("%s: %.17g against %.17g (tolerance %.3g)"):format(path, a, b, tol))
      close = close + 1
      if d > worst then worst, worst_at = d, path end
    end
  elseif type(a) ~= "number" then
    check.eq(a, b, path)
  end
end
walk(A, B, "")
print(("streamed summary: %d numbers identical, %d within round-off (largest difference %.3g at %s)")
  :format(exact, close, worst, worst_at))
check.ok(worst < 1e-12, "no streamed number moves by 0.001 nm or more")
check.raises({ "holds no samples" }, function() return sr:column "e_x" end)
check.raises({ "holds no samples" }, function() return sr.core:write_csv(nil, {}) end)
check.raises({ "wrote its result set to" }, function() return sr:write(str_dir) end)
check.raises({ "holds the metrics of the options it ran with", "simulate again" }, function() return analysis.metrics(sr, { slit = 4e-3 }) end)
check.raises({ "settling times of the windows it ran with" }, function() return sr:settling { x = 1e-9, thz = 1e-9 } end)
check.eq(select(4, sr.core:scan_info()), select(4, run.core:scan_info()), "the streamed run's scan speed, taken from the trajectory")

-- the scan speed known before a run (model:scan_speed, selected in bounded
-- memory by narrowing histograms) is the median of the recorded run's, also
-- when the speeds are too many for one pass (150 000 pairs at 200 kHz)
local fast = ns.stage "single_axis_reference"
fast:set("solver.sample_rate", 2e5)
local fm = fast:compile()
local fr = fm:simulate(assert(fm:equilibrium()).x)
check.ok(fr:stats().samples > 300000, "a long recording")
check.eq(fm:scan_speed(), select(4, fr:scan_info()), "scan speed before and after the run")

check.raises({ "windows.x must be a finite number" }, function() return run:settling { x = "a", thz = 1 } end)
check.raises({ "bad argument #1 'windows'" }, function() return run:settling(3) end)
check.done "test_recording"
