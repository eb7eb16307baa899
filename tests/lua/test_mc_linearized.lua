-- The linearized yield of the tolerance Monte Carlo (nanostage.linearized,
-- docs/MONTE_CARLO.md "Linearized yield") on the packaging stage of S5 over a
-- 5 mm step (0.1 s; a run is a fraction of a second): a pad group's offset
-- (bs_v.dx, CVODES through the pads' markers), a motor's offset (drive.y.dx,
-- CVODES), the base plane's flatness PV inside a library component
-- (CVODES through the surface's amplitude factor) and an interferometer
-- mirror's height (metrology.x.dz: the kernel cannot move the sensors'
-- layout, so central differences of full runs, h = 0.1 σ). Checked:
-- 1. every CVODES gradient of every metric part against central differences
--    of full runs built here (h = 1e-2 of the parameter's scale; BDF with
--    the tolerances × 1e-2 for both): |CVODES − FD| ≤ 1e-4 |FD| + 1e-14 m/σ
--    (the floor: a gradient error that moves the metric by less than 1e-14 m
--    over one σ of the parameter is below the runs' convergence, atol 1e-15 m;
--    it decides only e_x's PE std over bs_v.dx, 1e-14 m per σ in all);
-- 2. in the linear regime (σ of 0.2 mm and 0.01 µm) the linear model is the
--    runs: R² ≥ 0.99 and max |error| ≤ 0.1 of the metric's spread for the
--    metrics that vary (measured: R² 0.9999 and 0.997, max |error| 0.03 nm
--    of 1.7 and 0.33 nm for the PE means), and every design's verdict the
--    run's (the limits are far from the metrics);
-- 3. the large sample of the linear model against the normal probability (the
--    PV's normal truncated at ±5 σ: 6e-7 of probability off, beside 6e-3):
--    with normal parameters a part is normal, m0 + N(0, Σ g_k² σ_k²), so
--    P(x < m0 + σ/2) = Φ(1/2) and P(|x| < |m0| + σ) = Φ((|m0| + σ − m0)/σ) −
--    Φ((−|m0| − σ − m0)/σ); 1e5 random draws: |yield − P| ≤ 4 √(P(1 − P)/1e5);
-- 4. the report's section, its figure and summary.json; --no-linearized;
-- 5. the sensitivities' error test at a symmetric nominal design.
local check = require "check"
local ns = require "nanostage"
local mc = require "nanostage.mc"
local linearized = require "nanostage.linearized"
local mc_cases = require "nanostage.mc_cases"
local analysis = require "nanostage.analysis"
local json = require "nanostage.json"

local tmp = check.tmpdir "mclin"
local lib = tmp .. "/lib"
assert(ns.core.fs_mkdir_p(lib .. "/trajectories"))
assert(ns.core.fs_mkdir_p(lib .. "/tolerances"))
check.write(lib .. "/trajectories/lin_step.yaml", [[
kind: trajectory
name: lin_step
source: "a short step for the linearized Monte Carlo test"
settle: 0.05 s
segments:
  - {kind: dwell, duration: 0.01 s}
  - {kind: move, axis: x, distance: 5 mm, vmax: 250 mm/s, amax: 9.81 m/s2, role: step}
  - {kind: dwell, duration: 0.06 s}
]])
local file = lib .. "/tolerances/lin_s5.yaml"
check.write(file, [[
kind: tolerances
name: lin_s5
stage: htype_packaging_optimized
parameters:
  bs_v.dx: {dist: normal, sigma: 0.2 mm}
  drive.y.dx: {dist: normal, sigma: 0.2 mm}
  flatness.bs_xy.tolerance: {component: guide_0p5um_wavy, dist: truncated_normal, nominal: 0.2 um, sigma: 0.01 um,
                             lower: -0.05 um, upper: 0.05 um}
  metrology.x.dz: {dist: normal, sigma: 0.2 mm}
metrics:
  pe_mean: {signals: [e_x, e_y], group: PE, stat: mean, reduce: maxabs}
  pe_mean_sb_removed: {signals: [e_x, e_y], group: PE0, stat: mean, reduce: maxabs}
  pe_std: {signals: [e_x, e_y], group: PE, stat: std, reduce: max}
  x_mean: {signals: [e_x], group: PE, stat: mean, reduce: max}
specifications:
  as_is:
    - {metric: pe_mean, op: "<", limit: 20 nm}
  steady:
    - {metric: pe_std, op: "<", limit: 5 nm}
simulate: {trajectory: lin_step, integrator: bdf_dense, tol_scale: 0.01}
sampling: {n: 6, seed: 5, method: random, indices: false}
]])
ns.add_path(lib)

local r = mc.run(file, { dir = tmp .. "/out", workers = 0 })
local lin = r.linearized
check.ok(lin and lin.kind == "linearized", "the linearized estimate was made: " .. tostring(lin and (lin.error or lin.why)))
local spec = r.spec
local method = {}
for _, e in ipairs(lin.params) do method[e.path] = e end
for _, p in ipairs { "bs_v.dx", "drive.y.dx", "flatness.bs_xy.tolerance" } do
  check.eq(method[p].method, "CVODES", p .. ": by CVODES")
end
check.eq(method["metrology.x.dz"].method, "FD", "metrology.x.dz: by central differences")
check.near(method["metrology.x.dz"].h, 0.1 * 0.2e-3, 1e-15, "its increment: 0.1 σ")
check.ok(method["metrology.x.dz"].why:find "cannot move", "the reason it is not CVODES: " .. method["metrology.x.dz"].why)
check.eq(lin.runs.sensitivity, 1, "one CVODES run")
check.eq(lin.runs.fd, 2, "two runs of differences")

-- 1. CVODES against central differences of full runs
local fdlib = tmp .. "/fdlib"
local runs = {}
local function parts_at(path, x)
  local values = {}
  for _, p in ipairs(spec.params) do values[p.path] = p.nominal end
  values[path] = x
  local c = mc_cases.at(spec, values, path, fdlib)
  return c
end
local want = {}
for _, p in ipairs(spec.params) do
  if method[p.path].method == "CVODES" then
    local h = 1e-2 * (p.nominal ~= 0 and math.abs(p.nominal) or 0.01)
    want[p.path] = { h = h, plus = parts_at(p.path, p.nominal + h), minus = parts_at(p.path, p.nominal - h) }
  end
end
ns.add_path(fdlib) -- after the derived components are written
local function metrics_of(case)
  local st = mc_cases.apply(ns.stage(spec.stage), case)
  return analysis.metrics(st:simulate(spec.simulate))
end
for _, w in pairs(want) do w.mp, w.mm = metrics_of(w.plus), metrics_of(w.minus) end
local worst = 0
print(("%-26s %-16s %14s %14s %9s"):format("parameter", "part", "CVODES", "FD", "diff/tol"))
for _, name in ipairs(lin.metrics) do
  local m = spec.metrics[name]
  for _, q in ipairs(lin.parts[name]) do
    for path, w in pairs(want) do
      local fd = (analysis.value(w.mp, q.signal, m.group, m.stat) - analysis.value(w.mm, q.signal, m.group, m.stat))
        / (2 * w.h)
      local got, sd = q.g[path], method[path].sd
      local tol = 1e-4 * math.abs(fd) + 1e-14 / sd
      print(("%-26s %-16s %+14.6e %+14.6e %9.2e"):format(path, q.key, got, fd, math.abs(got - fd) / tol))
      worst = math.max(worst, math.abs(got - fd) / tol)
      check.ok(math.abs(got - fd) <= tol, ("∂(%s)/∂%s: CVODES %.6e, FD %.6e"):format(q.key, path, got, fd))
    end
  end
end
print(("worst |CVODES − FD| / tolerance: %.3f"):format(worst))

-- 2. the linear regime: the linear model is the runs
for _, name in ipairs(lin.metrics) do
  local e = lin.errors[name]
  check.eq(e.n, 6, name .. ": every run compared")
  print(("%-20s R² %.6f, max |error| %.3g m, rms %.3g m, spread %.3g m"):format(name, e.r2 or 0 / 0, e.max, e.rms,
    e.spread))
  if e.spread > 1e-12 then
    check.ok(e.r2 >= 0.99, ("%s: R² %.6f ≥ 0.99"):format(name, e.r2))
    check.ok(e.max <= 0.1 * e.spread, ("%s: max |error| %.3g ≤ 0.1 of the spread %.3g"):format(name, e.max, e.spread))
  end
end
for si, y in ipairs(lin.yield) do
  check.eq(y.agree, y.runs, spec.specs[si].name .. ": every design's linearized verdict is the run's")
  check.eq(y.designs, #r.design, spec.specs[si].name .. ": on the same designs")
end

-- 3. the linear model's large sample against the normal probability
local q = lin.parts.x_mean[1]
local var = 0
for _, e in ipairs(lin.params) do var = var + (q.g[e.path] * e.sd) ^ 2 end
local sigma = math.sqrt(var)
check.ok(sigma > 0, "x_mean varies")
local L1, L2 = q.m0 + sigma / 2, math.abs(q.m0) + sigma
local alt = {}
for k, v in pairs(spec) do alt[k] = v end
setmetatable(alt, getmetatable(spec))
alt.metrics = {}
for k, v in pairs(spec.metrics) do alt.metrics[k] = v end
alt.metrics.x_abs = { name = "x_abs", signals = { "e_x" }, group = "PE", stat = "mean", reduce = "maxabs", unit = "m" }
alt.specs = { { name = "below", rules = { { metric = "x_mean", op = "<", limit = L1 } } },
              { name = "band", rules = { { metric = "x_abs", op = "<", limit = L2 } } } }
local lin2 = {}
for k, v in pairs(lin) do lin2[k] = v end
lin2.metrics = { "x_mean", "x_abs" }
lin2.parts = { x_mean = lin.parts.x_mean, x_abs = lin.parts.x_mean }
linearized.evaluate(lin2, alt, r.factors, r.design, { method = "random", seed = 7, n = 100000 })
local Phi = ns.core.gauss_cdf
local P = { Phi(0.5), Phi((L2 - q.m0) / sigma) - Phi((-L2 - q.m0) / sigma) }
for i, y in ipairs(lin2.yield) do
  local tol = 4 * math.sqrt(P[i] * (1 - P[i]) / 1e5)
  print(("%s: linear-model yield %.5f of 1e5, normal probability %.5f (tolerance %.4f)"):format(y.spec, y.large, P[i],
    tol))
  check.ok(math.abs(y.large - P[i]) <= tol, ("%s: %.5f vs %.5f"):format(y.spec, y.large, P[i]))
  check.ok(y.lo <= y.large and y.large <= y.hi, y.spec .. ": inside its Wilson interval")
end

-- 4. the report, its figure, summary.json; --no-linearized
local rep = check.read(tmp .. "/out/report.md")
check.contains(rep, { "## Linearized yield", "linearized, same designs", "CVODES", "central FD, h = 0.02 mm",
  "`flatness.bs_xy.tolerance` [per µm]", "R²", "linearized.png" }, "report.md")
check.ok(ns.core.fs_exists(tmp .. "/out/linearized.png"), "linearized.png written")
local sum = json.decode(check.read(tmp .. "/out/summary.json"))
check.ok(sum.linearized and #sum.linearized.parameters == 4 and sum.linearized.yield[1].large, "summary.json: linearized")
check.eq(sum.linearized.parameters[1].method ~= nil, true, "summary.json: each parameter's method")
local r2 = mc.run(file, { dir = tmp .. "/out", workers = 0, linearized = false })
check.ok(r2.linearized == nil and not check.read(tmp .. "/out/report.md"):find "## Linearized yield",
  "linearized = false: no estimate")
check.raises({ "opts.linearized must be true or false" }, mc.run, file, { dir = tmp .. "/x", linearized = "yes" })

-- 5. the sensitivities' error test: at a symmetric nominal design (the
-- single-axis slide, every offset zero) the state rests in pitch, which the
-- motor's height excites; on the state's steps alone ∂(e_θy PE mean)/∂drive.dz
-- was 36 % off (-0.232 against -0.364 nrad/mm), in the error test (the
-- linearized estimate's CVODES run) within 1e-3 of central differences
local slide = ns.stage "single_axis_reference"
local sres = require("nanostage.sensitivity").analyze(slide, { "drive.dz" },
  { trajectory = "lin_step", error_control = true })
local function pitch(dz)
  local s = slide:copy()
  s:set_si("drive.dz", dz)
  return analysis.metrics(s:simulate { trajectory = "lin_step" }).e_thy.PE.mean
end
local sfd = (pitch(1e-4) - pitch(-1e-4)) / 2e-4
local sgot = sres.gradients["drive.dz"].e_thy.PE.mean
print(("symmetric slide: ∂(e_θy PE mean)/∂drive.dz CVODES %.6e, FD %.6e rad/m"):format(sgot, sfd))
check.ok(math.abs(sgot - sfd) <= 1e-3 * math.abs(sfd), "with the sensitivities in the error test: within 1e-3 of FD")
check.rmtree(tmp)
check.done "test_mc_linearized"
