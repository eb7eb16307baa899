-- `nanostage mc` end to end on a cheap stage (the single-axis slide on a
-- 5 mm step, 24 runs): the report and its data exist; the yield equals the
-- passing sample runs / their count recomputed from samples.csv; the same seed
-- and N give samples.csv and summary.json bit for bit with 1 and 2 workers, and
-- on a resumed run; another seed another sample. Tolerance-file errors name
-- file:line:col (docs/MONTE_CARLO.md).
local check = require "check"
local json = require "nanostage.json"
local ns = require "nanostage"

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_mc: NANOSTAGE_EXE not set, skipped"
  return
end
local tmp = check.tmpdir "mc"
local lib = tmp .. "/lib"
assert(ns.core.fs_mkdir_p(lib .. "/trajectories"))
assert(ns.core.fs_mkdir_p(lib .. "/tolerances"))

local put, q, sh = check.write, check.q, check.sh
local function read(path) return assert(check.read(path), path) end

put(lib .. "/trajectories/mc_short.yaml", [[
kind: trajectory
name: mc_short
source: "a short step for the Monte Carlo test"
settle: 0.05 s
segments:
  - {kind: dwell, duration: 0.01 s}
  - {kind: move, axis: x, distance: 5 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: step}
  - {kind: dwell, duration: 0.06 s}
]])
local TOL = [==[
kind: tolerances
name: mc_tiny
stage: single_axis_reference
parameters:
  drive.dz: {dist: uniform, half_width: 2 mm}
  carriage.mass: {dist: truncated_normal, sigma: 0.5 kg, lower: -1 kg, upper: 1 kg}
  side.bearing: {dist: choice, values: [orifice_40mm_5bar, orifice_40mm_6bar]}
  metrology.x.dy: {dist: normal, sigma: 0.5 mm}
  metrology.x.dz: {dist: normal, sigma: 0.5 mm}
groups:
  - {name: abbe, parameters: [metrology.x.dy, metrology.x.dz], correlation: [[1, 0.5], [0.5, 1]]}
metrics:
  pitch: {signals: [e_thy], group: AL, stat: maxabs}
  settle_std: {signals: [e_x, e_z], group: PE, stat: std, reduce: max}
specifications:
  tight:
    - {metric: pitch, op: "<", limit: LIMIT}
  loose:
    - {metric: pitch, op: "<", limit: 1 mrad}
    - {metric: settle_std, op: "<=", limit: 1 mm}
simulate: {trajectory: mc_short}
sampling: {n: 4, seed: 3, method: lhs, bootstrap: 50}
]==]
local file = lib .. "/tolerances/mc_tiny.yaml"
put(file, (TOL:gsub("LIMIT", "20 nrad")))
local env = "NANOSTAGE_PATH=" .. q(lib) .. " "
local function mc(dir, extra)
  return sh(("%s%s mc %s -o %s %s"):format(env, q(exe), q(file), q(dir), extra or ""))
end

-- one run with 1 worker, one with 2: the same files, bit for bit
local d1, d2 = tmp .. "/w1", tmp .. "/w2"
local out, code = mc(d1, "--workers 1")
check.eq(code, 0, "nanostage mc --workers 1\n" .. out)
check.contains(out, { "tight: yield", "95 % Wilson interval", "24 runs (0 failed)" }, "the yields on the terminal")
out, code = mc(d2, "--workers 2")
check.eq(code, 0, "nanostage mc --workers 2\n" .. out)
for _, f in ipairs { "samples.csv", "summary.json" } do
  check.ok(read(d1 .. "/" .. f) == read(d2 .. "/" .. f), f .. ": identical with 1 and 2 workers")
end
for _, f in ipairs { "report.md", "hist_pitch.png", "hist_settle_std.png", "indices_meets_tight.png", "runs/manifest.json" } do
  check.ok(ns.core.fs_exists(d1 .. "/" .. f), f .. " written")
end
local rep = read(d1 .. "/report.md")
check.contains(rep, { "## Yield", "Wilson", "## Contributors", "first order S", "total T", "`abbe`", "`drive.dz`",
  "hist_pitch.png", "## Linearized yield", "Not computed: `side.bearing` is a discrete choice" }, "report.md")

-- the yield recomputed from samples.csv: the sample runs (matrices A and B) that meet each specification
local summary = json.decode(read(d1 .. "/summary.json"))
local lines = {}
for l in read(d1 .. "/samples.csv"):gmatch "[^\n]+" do lines[#lines + 1] = l end
local head = {}
for h in lines[1]:gmatch "[^,]+" do head[#head + 1] = h end
local col = {}
for i, h in ipairs(head) do col[h] = i end
check.eq(#lines - 1, 24, "samples.csv: one row per run: N (k + 2) = 4 (4 + 2)")
check.eq(summary.runs, 24, "summary: runs")
local tight_pass, loose_pass, nsample = 0, 0, 0
for i = 2, #lines do
  local cells = {}
  for c in (lines[i] .. ","):gmatch "([^,]*)," do cells[#cells + 1] = c end
  local m = cells[col.matrix]
  if m == "A" or m == "B" then
    nsample = nsample + 1
    if cells[col["meets tight"]] == "1" then tight_pass = tight_pass + 1 end
    if cells[col["meets loose"]] == "1" then loose_pass = loose_pass + 1 end
    -- the verdict is the rule on the metric
    local pitch = tonumber(cells[col["pitch [rad]"]])
    check.eq(cells[col["meets tight"]] == "1", pitch < 20e-9, "row " .. i .. ": meets tight ⇔ pitch < 20 nrad")
  end
end
check.eq(nsample, 8, "the sample: the 2N rows of A and B")
local by = {}
for _, y in ipairs(summary.yield) do by[y.spec] = y end
check.eq(by.tight.pass, tight_pass, "tight: passing runs")
check.eq(by.tight.total, nsample, "tight: sample size")
check.near(by.tight.yield, tight_pass / nsample, 1e-15, "tight: yield = passing / N")
check.eq(by.loose.pass, loose_pass, "loose: passing runs")
check.ok(by.tight.lo <= by.tight.yield and by.tight.yield <= by.tight.hi, "the yield inside its interval")
check.ok(tight_pass > 0 and tight_pass < nsample, ("the tight limit splits the sample (%d of %d)"):format(tight_pass, nsample))
check.ok(summary.sensitivity.pitch.first and #summary.sensitivity.pitch.first == 4, "Sobol' indices of 4 factors")

-- a second run resumes: nothing computed, the same files
out, code = mc(d1, "--workers 2")
check.eq(code, 0, "resumed run\n" .. out)
check.ok(read(d1 .. "/summary.json") == read(d2 .. "/summary.json"), "a resumed run writes the same summary")
check.contains(read(d1 .. "/report.md"), { "(0 computed here, " }, "the resumed run reused every run")
-- another seed, another sample
out, code = mc(tmp .. "/s4", "--seed 4 --no-indices --workers 2 --hdf5")
check.eq(code, 0, "--seed 4\n" .. out)
check.ok(read(tmp .. "/s4/samples.csv") ~= read(d1 .. "/samples.csv"), "another seed gives other samples")
-- (a frontier: "24 runs", the Saltelli design's count, contains "4 runs")
check.ok(out:find "%f[%d]4 runs %(0 failed%)", "--no-indices: N runs, not the Saltelli design's\n" .. out)
local h5 = {}
for _, f in ipairs(ns.core.fs_list(tmp .. "/s4/runs") or {}) do if f:match "%.h5$" then h5[#h5 + 1] = f end end
check.eq(#h5, 1, "--hdf5: the runs' case table as one HDF5 file in DIR/runs")

-- tolerance-file errors with file:line:col, through `nanostage mc` and `nanostage check`
local bad = tmp .. "/bad"
assert(ns.core.fs_mkdir_p(bad))
local function refused(name, text, subs)
  local path = bad .. "/" .. name .. ".yaml"
  put(path, text)
  local o, c = sh(("%s%s mc %s -o %s"):format(env, q(exe), q(path), q(tmp .. "/never")))
  check.eq(c, 1, name .. ": status\n" .. o)
  for i, s in ipairs(subs) do subs[i] = s:gsub("FILE", path) end
  check.contains(o, subs, name)
  local o2, c2 = sh(("%s%s check %s"):format(env, q(exe), q(path)))
  check.eq(c2, 1, name .. ": nanostage check status")
  check.contains(o2, { subs[1] }, name .. ": nanostage check")
end
local function variant(from, to) return (TOL:gsub("LIMIT", "20 nrad"):gsub("name: mc_tiny", "name: " .. to[1]):gsub(from, to[2])) end
refused("path", variant("drive.dz: {", { "bad_path", "drive.dzz: {" }),
  { "FILE:5:14: parameters.drive.dzz: no parameter 'drive.dzz' in the template single_axis (did you mean 'drive.dz'?)" })
refused("unbounded", variant("carriage.mass: {dist: truncated_normal, sigma: 0.5 kg, lower: %-1 kg, upper: 1 kg}",
  { "bad_unbounded", "carriage.mass: {dist: normal, sigma: 0.5 kg}" }),
  { "FILE:6:25: parameters.carriage.mass.dist: the normal values of carriage.mass reach -inf kg .. inf kg, outside its range",
    "use truncated_normal" })
refused("unit", variant("half_width: 2 mm", { "bad_unit", "half_width: 2 kg" }),
  { "FILE:5:41: parameters.drive.dz.half_width: expected a length (e.g. '5 mm'), found '2 kg'" })
refused("dist", variant("dist: uniform", { "bad_dist", "dist: uniforn" }),
  { "FILE:5:20: parameters.drive.dz.dist: expected one of normal, uniform, truncated_normal, choice, found 'uniforn' (did you mean 'uniform'?)" })
refused("choice", variant("orifice_40mm_6bar]", { "bad_choice", "orifice_40mm_7bar]" }),
  { "FILE:7:40: parameters.side.bearing.values: values[2]: unknown bearing 'orifice_40mm_7bar'" })
refused("symmetric", variant("%[%[1, 0.5%], %[0.5, 1%]%]", { "bad_symmetric", "[[1, 0.5], [0.6, 1]]" }),
  { "FILE:11:77: groups.1.correlation: the matrix is not symmetric: entry (2, 1) differs from (1, 2)" })
refused("pd", variant("%[%[1, 0.5%], %[0.5, 1%]%]", { "bad_pd", "[[1, 1], [1, 1]]" }),
  { "FILE:11:77: groups.1.correlation: the matrix is not positive definite" })
refused("metric", variant("metric: pitch, op: \"<\", limit: 1 mrad", { "bad_metric", "metric: pich, op: \"<\", limit: 1 mrad" }),
  { "FILE:19:16: specifications.loose.1.metric: no metric 'pich' (did you mean 'pitch'?)" })
refused("limit", variant("limit: 1 mm", { "bad_limit", "limit: 1 kg" }),
  { "FILE:20:45: specifications.loose.2.limit: expected a length (e.g. '5 mm'), found '1 kg'" })
refused("group", variant("metrology.x.dy: {dist: normal, sigma: 0.5 mm}", { "bad_group",
  "metrology.x.dy: {dist: uniform, half_width: 0.5 mm}" }),
  { "FILE:11:30: groups.1.parameters: parameters[1]: 'metrology.x.dy' is uniform; a correlated group takes normal parameters" })
refused("stage", variant("stage: single_axis_reference", { "bad_stage", "stage: single_axis_referense" }),
  { "FILE:3:8: stage: unknown stage 'single_axis_referense' (did you mean 'single_axis_reference'?)" })

check.done "test_mc"
