-- What a run records and how its metrics are read: the state only on request
-- (model:simulate's options.state), the run's metrics computed in C on its
-- recording (analysis.metrics, run:settling) equal, bit for bit, those of the
-- same samples handed over as Lua arrays (the data path of analysis.metrics).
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
check.raises({ "windows.x must be a finite number" }, function() return run:settling { x = "a", thz = 1 } end)
check.raises({ "bad argument #1 'windows'" }, function() return run:settling(3) end)
check.done "test_recording"
