-- The linearized (first-order) yield of a tolerance Monte Carlo
-- (docs/MONTE_CARLO.md, "Linearized yield"): the gradients of every
-- per-signal part of the tolerance file's metrics (e_x PE mean, e_y PE0
-- mean, ...) with respect to every tolerance parameter at the nominal
-- design, by CVODES forward sensitivities (nanostage.sensitivity) where the
-- kernel can move the parameter and by central differences of full runs
-- where it cannot; each design's parts predicted as m0 + Σ g_k Δp_k, the
-- metric's reduce and the specifications applied to the predictions. The
-- linearized yield on the Monte Carlo's own designs and on a large sample of
-- the linear model (M.LARGE draws, the same distributions and seed rules),
-- the linearization errors (predicted against simulated), and the report's
-- section with its figure. nanostage.mc drives it:
--   local plan = linearized.prepare(spec, libdir)        -- before libdir is on the search path
--   local lin = linearized.gradients(plan, { dir = dir, workers = 2 })
--   linearized.evaluate(lin, factors, designs, { method = "sobol", seed = 1 })
--   print(lin.yield[1].same, lin.yield[1].large, lin.yield[1].lo, lin.yield[1].hi)
local core = require "nanostage.core"
local ns = require "nanostage"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"
local estimators = require "nanostage.estimators"
local mc_cases = require "nanostage.mc_cases"
local plot = require "nanostage.plot"
local sampling = require "nanostage.sampling"
local sensitivity = require "nanostage.sensitivity"
local sweep = require "nanostage.sweep"
local tolerances = require "nanostage.tolerances"

local M = {}

M.LARGE = 100000 -- draws of the linear model
M.FD_STEP = 0.1  -- the central differences' increment, in standard deviations of the parameter
M.CONFIDENCE = 0.95

-- the metric parts whose gradients exist: a phase group's mean, std, rms
-- (the kernel's groups, and PE0 = PE with the static value SB removed)
local SMOOTH = { mean = true, std = true, rms = true }
local GROUPS = { PE0 = true }
for _, g in ipairs(analysis.groups) do GROUPS[g] = true end

local SPEC = api.is("a spec of tolerances.resolve", function(v)
  return type(v) == "table" and getmetatable(v) == tolerances.Spec
end)
local PARAM = api.is("a numeric tolerance parameter (normal, uniform or truncated_normal)", function(v)
  if type(v) ~= "table" then return false end
  if v.dist == "normal" then return type(v.sigma) == "number" end
  if v.dist == "uniform" then return type(v.half_width) == "number" end
  return v.dist == "truncated_normal" and type(v.sigma) == "number" and type(v.lower) == "number"
    and type(v.upper) == "number"
end)
local REPORT = api.is("a report (nanostage.report.new)", function(v)
  local mt = type(v) == "table" and getmetatable(v)
  return mt and type(v.section) == "function" and type(v.table) == "function" and type(v.para) == "function"
    and type(v.figure) == "function" and type(v.parts) == "table" or false
end)
local NOTE = api.is("a result of linearized.gradients or a note {why | error}", function(v)
  return type(v) == "table" and (v.kind == "linearized" or type(v.why) == "string" or type(v.error) == "string")
end)
local YIELDS = api.list_of("the sampled yields {spec, yield, lo, hi}", api.record("a yield {yield, lo, hi}",
  { yield = "number", lo = "number", hi = "number" }))
local PLAN = api.is("a plan of linearized.prepare", function(v) return type(v) == "table" and v.kind == "plan" end)
local LIN = api.is("a result of linearized.gradients", function(v) return type(v) == "table" and v.kind == "linearized" end)

local function fail(msg) error(msg, 0) end

-- the standard deviation of a parameter's distribution (SI)
function M.sd(p)
  api.arg("linearized.sd", 1, "p", p, PARAM)
  if p.dist == "normal" then return p.sigma end
  if p.dist == "uniform" then return p.half_width / math.sqrt(3) end
  -- truncated normal on [a, b] (in σ): σ² (1 + (a φ(a) − b φ(b))/Z − ((φ(a) − φ(b))/Z)²)
  local a, b = p.lower / p.sigma, p.upper / p.sigma
  local function phi(x) return math.exp(-x * x / 2) / math.sqrt(2 * math.pi) end
  local Z = core.gauss_cdf(b) - core.gauss_cdf(a)
  local r = (phi(a) - phi(b)) / Z
  return p.sigma * math.sqrt(math.max(0, 1 + (a * phi(a) - b * phi(b)) / Z - r * r))
end

-- the display scale and unit of a parameter (by its spread) and of a metric
local function param_unit(p)
  if p.unit == "m" then
    if M.sd(p) >= 1e-4 then return 1e3, "mm" end
    return 1e6, "µm"
  end
  if p.unit == "rad" then return 1e6, "µrad" end
  return 1, (p.unit and p.unit ~= "1") and p.unit or ""
end
local function metric_unit(m)
  if m.unit == "rad" then return 1e9, "nrad" end
  return 1e9, "nm"
end

-- the key of a metric part (signal, group, stat)
local function part_key(sig, m) return ("%s %s %s"):format(sig, m.group, m.stat) end

-- linearized.prepare(spec, libdir) -> plan: what the gradients need, with the
-- derived components of the nominal design and of every variant written to
-- libdir (nanostage.mc_cases.at; call before libdir goes on the search
-- path: the library's index is read once). plan.why says why there is no
-- linearization (a discrete choice among the parameters); plan.skipped =
-- {metric = why} names the metrics without gradients (a statistic that is
-- not a mean, std or rms).
function M.prepare(spec, libdir)
  api.arg("linearized.prepare", 1, "spec", spec, SPEC)
  api.arg("linearized.prepare", 2, "libdir", libdir, "string")
  local plan = { kind = "plan", spec = spec, libdir = libdir, nominal = {}, metrics = {}, skipped = {}, params = {} }
  for _, p in ipairs(spec.params) do
    if p.dist == "choice" then
      plan.why = ("`%s` is a discrete choice: a first-order model needs numeric parameters"):format(p.path)
      return plan
    end
    plan.nominal[p.path] = p.nominal
  end
  for _, name in ipairs(spec.metric_names) do
    local m = spec.metrics[name]
    if not SMOOTH[m.stat] or not GROUPS[m.group] then
      plan.skipped[name] = ("%s %s is not a smooth statistic (a mean, std or rms of a phase group)"):format(m.group,
        m.stat)
    else
      plan.metrics[#plan.metrics + 1] = name
    end
  end
  if #plan.metrics == 0 then
    plan.why = "no metric is a smooth statistic (a mean, std or rms of a phase group)"
    return plan
  end
  plan.case = mc_cases.at(spec, plan.nominal, "nominal", libdir)
  -- every variant a parameter may need: ±1e-4 of its scale (the description's
  -- differences, sensitivity.parameter_at) and ± FD_STEP σ (central differences)
  for _, p in ipairs(spec.params) do
    local sd = M.sd(p)
    local e = { p = p, sd = sd, h_fd = M.FD_STEP * sd, h_desc = sensitivity.increment(p.nominal), desc = {}, fd = {} }
    local function at(h)
      local values = {}
      for k, v in pairs(plan.nominal) do values[k] = v end
      values[p.path] = p.nominal + h -- the value sensitivity.parameter_at asks for, bit for bit
      return mc_cases.at(spec, values, ("%s %+.6g"):format(p.path, h), libdir)
    end
    if p.ref then e.desc[p.nominal + e.h_desc], e.desc[p.nominal - e.h_desc] = at(e.h_desc), at(-e.h_desc) end
    e.fd[1], e.fd[-1] = at(e.h_fd), at(-e.h_fd)
    plan.params[#plan.params + 1] = e
  end
  return plan
end

-- the gradients of the parts by CVODES: params resolved (or moved to fd with
-- the reason), the run's result
local function cvodes(stage, plan, cv, fd, simopts)
  local params = {}
  for _, e in ipairs(cv) do params[#params + 1] = e.par end
  while #params > 0 do
    local ok, r = pcall(sensitivity.analyze_parameters, stage, params, simopts)
    if ok then return r end
    local msg = tostring(r)
    local name = msg:match "sensitivity parameter '([^']+)'"
    local at
    for i, e in ipairs(cv) do if e.p.path == name then at = i end end
    if not at then
      -- the run itself cannot have sensitivities (an ARKODE integrator, a sampled servo): all by differences
      for _, e in ipairs(cv) do
        e.why = msg:match "^[^\n]*"
        fd[#fd + 1] = e
      end
      return nil
    end
    local e = table.remove(cv, at)
    table.remove(params, at)
    e.why = msg:match "^[^\n]*"
    fd[#fd + 1] = e
  end
  return nil
end

-- a part's value (SI) in a run's metrics
local function part_value(metrics, sig, m) return analysis.value(metrics, sig, m.group, m.stat) end

-- the gradient of a part from a sensitivity result: PE0 from PE and SB
local function part_gradient(res, path, sig, m, values)
  local g = ((res.gradients[path] or {})[sig]) or {}
  if m.group ~= "PE0" then return (g[m.group] or {})[m.stat] end
  local pe, sb = g.PE or {}, g.SB or {}
  local dmean = pe.mean and sb.mean and pe.mean - sb.mean
  if m.stat == "mean" then return dmean end
  if m.stat == "std" then return pe.std end
  local mean0, std = values.mean, values.std
  local rms = math.sqrt(std * std + mean0 * mean0)
  return dmean and pe.std and rms > 0 and (std * pe.std + mean0 * dmean) / rms or nil
end

-- linearized.gradients(plan, opts) -> lin: the nominal run and the
-- gradients. opts: dir (the Monte Carlo's directory; the differences' runs
-- go to DIR/linearized/runs, resumable), workers, progress (sweep.run's).
-- lin = {kind = "linearized", params = {{path, method = "CVODES" | "FD", h
-- (FD: the increment, SI), why (FD: why not CVODES), sd, nominal}}, parts =
-- {metric = {{signal, key, m0, g = {path = ∂/∂p (SI per SI)}}}}, metrics,
-- skipped, runs = {sensitivity = 0 | 1, fd = count}, wall_s}. Raises when
-- a run fails (the caller reports it).
function M.gradients(plan, opts)
  api.arg("linearized.gradients", 1, "plan", plan, PLAN)
  api.arg("linearized.gradients", 2, "opts", opts, "table")
  local t0 = core.proc_clock()
  local spec = plan.spec
  local base = ns.stage(spec.stage)
  local stage = mc_cases.apply(base:copy(), plan.case)
  -- the sensitivities in the error test: where the nominal state rests in a mode a parameter excites (a
  -- symmetric design) the state's steps do not resolve them (docs/SENSITIVITY.md)
  local simopts = { error_control = true }
  for k, v in pairs(spec.simulate or {}) do simopts[k] = v end
  -- the parameters the sensitivity layer can resolve, then the kernel
  local cv, fd = {}, {}
  for _, e in ipairs(plan.params) do
    local p = e.p
    local ok, par
    if p.ref then
      ok, par = pcall(sensitivity.parameter_at, stage, p.path, p.nominal, function(s, x)
        local c = e.desc[x]
        if not c then error(("no prepared variant of %s at %.17g"):format(p.path, x), 0) end
        mc_cases.apply(s, c)
      end)
    else
      ok, par = pcall(sensitivity.parameter, stage, p.path)
    end
    e.method, e.h, e.why = nil, nil, nil
    if ok then
      e.par = par
      cv[#cv + 1] = e
    else
      e.why = tostring(par):match "^[^\n]*"
      fd[#fd + 1] = e
    end
  end
  local res = #cv > 0 and cvodes(stage, plan, cv, fd, simopts) or nil
  for _, e in ipairs(cv) do e.method = "CVODES" end
  -- the central differences of full runs (and the nominal run without CVODES)
  local cases, at = {}, {}
  for _, e in ipairs(fd) do
    e.method, e.h = "FD", e.h_fd
    for _, sg in ipairs { 1, -1 } do
      cases[#cases + 1] = e.fd[sg]
      at[e.fd[sg]] = #cases
    end
  end
  if not res then cases[#cases + 1] = plan.case end
  local runs = {}
  if #cases > 0 then
    local sw = sweep.run(base, cases, { dir = opts.dir .. "/linearized/runs", workers = opts.workers, tolerate = true,
      simulate = spec.simulate, name = "mc linearized", progress = opts.progress })
    if sw.interrupted then fail "interrupted" end
    if #sw.failed > 0 then
      fail(("the run %s failed: %s"):format(sw.failed[1].label, sw.failed[1].message:match "^[^\n]*"))
    end
    for i, c in ipairs(sw.cases) do runs[i] = c.metrics end
  end
  local nominal = res and analysis.metrics(res.run) or runs[#cases]
  local lin = { kind = "linearized", params = {}, parts = {}, metrics = {}, skipped = {}, nominal = plan.nominal,
                runs = { sensitivity = res and 1 or 0, fd = #cases - (res and 0 or 1) } }
  for k, v in pairs(plan.skipped) do lin.skipped[k] = v end
  for _, e in ipairs(plan.params) do
    lin.params[#lin.params + 1] = { path = e.p.path, p = e.p, method = e.method, h = e.h, why = e.why, sd = e.sd,
                                    nominal = e.p.nominal }
  end
  for _, name in ipairs(plan.metrics) do
    local m = spec.metrics[name]
    local parts, missing = {}, nil
    for _, sig in ipairs(m.signals) do
      local m0 = part_value(nominal, sig, m)
      local q = { signal = sig, key = part_key(sig, m), m0 = m0, g = {} }
      for _, e in ipairs(plan.params) do
        local g
        if e.method == "CVODES" then
          local st = nominal[sig] and nominal[sig].PE0 or {}
          g = part_gradient(res, e.p.path, sig, m, { mean = st.mean, std = st.std })
        else
          local a, b = part_value(runs[at[e.fd[1]]], sig, m), part_value(runs[at[e.fd[-1]]], sig, m)
          g = a and b and (a - b) / (2 * e.h_fd)
        end
        if g == nil or m0 == nil then
          missing = missing or ((m0 == 0 and m.stat ~= "mean")
            and ("the nominal %s is 0, where a %s (a norm) has no derivative"):format(q.key, m.stat)
            or ("no gradient of %s with respect to %s (%s)"):format(q.key, e.p.path, e.method))
        end
        q.g[e.p.path] = g
      end
      parts[#parts + 1] = q
    end
    if missing then lin.skipped[name] = missing
    else
      lin.parts[name] = parts
      lin.metrics[#lin.metrics + 1] = name
    end
  end
  lin.wall_s = core.proc_clock() - t0
  return lin
end

-- the linear model's metric values {name = value} and parts at parameter values
local function predict(lin, spec, values)
  local mv, pv = {}, {}
  for _, name in ipairs(lin.metrics) do
    local ps = {}
    for i, q in ipairs(lin.parts[name]) do
      local y = q.m0
      for _, e in ipairs(lin.params) do y = y + q.g[e.path] * (values[e.path] - e.nominal) end
      ps[i] = y
    end
    pv[name] = ps
    mv[name] = mc_cases.reduce(spec.metrics[name], ps)
  end
  return mv, pv
end

-- whether every rule's metric of spec s is linearized
local function linear_spec(lin, s)
  local have = {}
  for _, name in ipairs(lin.metrics) do have[name] = true end
  for _, r in ipairs(s.rules) do if not have[r.metric] then return false end end
  return true
end

-- linearized.evaluate(lin, spec, factors, designs, opts): the linearized
-- yields and errors into lin. designs: the Monte Carlo's sample (each with
-- values, and metrics, parts, pass when its run succeeded); opts = {method,
-- seed, n = M.LARGE}. lin.yield = {{spec, same (the linear verdicts' share
-- of the designs), agree (designs whose run succeeded with the same verdict),
-- runs, large, pass, total, lo, hi (Wilson)}}, lin.errors = {metric = {n,
-- max, rms, r2, spread (the simulated std)}}, lin.points = {metric = {sim,
-- pred}}, lin.shares = {part key = {path = share of the linear variance}}.
function M.evaluate(lin, spec, factors, designs, opts)
  api.arg("linearized.evaluate", 1, "lin", lin, LIN)
  api.arg("linearized.evaluate", 2, "spec", spec, SPEC)
  api.arg("linearized.evaluate", 3, "factors", factors, "table")
  api.arg("linearized.evaluate", 4, "designs", designs, api.list_of("a list of designs with values",
    api.record("a design {values}", { values = "table" })))
  api.arg("linearized.evaluate", 5, "opts", opts, api.record("options {method, seed}", { method = "string" }))
  if #designs == 0 then fail "linearized.evaluate: no designs" end
  local nlarge = opts.n or M.LARGE
  lin.yield, lin.errors, lin.points, lin.shares, lin.large_n = {}, {}, {}, {}, nlarge
  lin.large_method, lin.large_seed = opts.method, opts.seed
  -- on the Monte Carlo's designs
  local pred = {}
  for i, dsg in ipairs(designs) do pred[i] = predict(lin, spec, dsg.values) end
  for _, name in ipairs(lin.metrics) do
    local sim, pr = {}, {}
    for i, dsg in ipairs(designs) do
      if dsg.metrics and dsg.metrics[name] then sim[#sim + 1], pr[#pr + 1] = dsg.metrics[name], pred[i][name] end
    end
    local e = { n = #sim, max = 0, rms = 0 }
    local mean = 0
    for i = 1, #sim do
      local d = pr[i] - sim[i]
      e.max, e.rms, mean = math.max(e.max, math.abs(d)), e.rms + d * d, mean + sim[i]
    end
    if #sim > 0 then
      mean = mean / #sim
      local ss = 0
      for i = 1, #sim do ss = ss + (sim[i] - mean) ^ 2 end
      e.r2 = ss > 0 and 1 - e.rms / ss or nil
      e.spread = math.sqrt(ss / #sim)
      e.rms = math.sqrt(e.rms / #sim)
    end
    lin.errors[name], lin.points[name] = e, { sim = sim, pred = pr }
  end
  -- the large sample of the linear model
  local d = 0
  for _, f in ipairs(factors) do d = d + f.dims end
  local U = sampling.unit(opts.method, nlarge, d, opts.seed, false)
  local large = {}
  for si in ipairs(spec.specs) do large[si] = 0 end
  for j = 1, nlarge do
    local values = sampling.point(factors, U[j])
    local mv = predict(lin, spec, values)
    for si, s in ipairs(spec.specs) do
      if linear_spec(lin, s) and mc_cases.meets(s, mv) then large[si] = large[si] + 1 end
    end
    U[j] = nil
  end
  for si, s in ipairs(spec.specs) do
    local y = { spec = s.name }
    if linear_spec(lin, s) then
      local pass, agree, runs = 0, 0, 0
      for i, dsg in ipairs(designs) do
        local ok = mc_cases.meets(s, pred[i])
        if ok then pass = pass + 1 end
        if dsg.metrics and next(dsg.metrics) then
          runs = runs + 1
          if ok == dsg.pass[si] then agree = agree + 1 end
        end
      end
      y.same, y.same_pass, y.designs, y.agree, y.runs = pass / #designs, pass, #designs, agree, runs
      y.pass, y.total, y.large = large[si], nlarge, large[si] / nlarge
      y.lo, y.hi = estimators.wilson(large[si], nlarge, M.CONFIDENCE)
    else
      y.why = "a rule's metric is not linearized"
    end
    lin.yield[si] = y
  end
  -- the linear variance shares (independent parameters: (g σ)² / Σ)
  for _, name in ipairs(lin.metrics) do
    for _, q in ipairs(lin.parts[name]) do
      local tot, sh = 0, {}
      for _, e in ipairs(lin.params) do
        sh[e.path] = (q.g[e.path] * e.sd) ^ 2
        tot = tot + sh[e.path]
      end
      for k, v in pairs(sh) do sh[k] = tot > 0 and v / tot or 0 end
      lin.shares[q.key] = sh
    end
  end
  return lin
end

-- linearized.summary(lin) -> what summary.json holds of it (SI)
function M.summary(lin)
  api.arg("linearized.summary", 1, "lin", lin, NOTE)
  if lin.kind ~= "linearized" then return { error = lin.error or lin.why } end
  local params = {}
  for i, e in ipairs(lin.params) do
    params[i] = { path = e.path, method = e.method, h = e.h, why = e.why, sd = e.sd, nominal = e.nominal }
  end
  local parts = {}
  for name, ps in pairs(lin.parts) do
    parts[name] = {}
    for i, q in ipairs(ps) do
      parts[name][i] = { signal = q.signal, part = q.key, m0 = q.m0, gradient = q.g, share = lin.shares[q.key] }
    end
  end
  local errs = {}
  for name, e in pairs(lin.errors or {}) do errs[name] = { n = e.n, max = e.max, rms = e.rms, r2 = e.r2, spread = e.spread } end
  return { parameters = params, parts = parts, skipped = lin.skipped, yield = lin.yield, errors = errs,
           large = { n = lin.large_n, method = lin.large_method, seed = lin.large_seed,
                     interval = "Wilson score, 95 %" }, runs = lin.runs }
end

-- the figure: predicted against simulated, one panel per linearized metric
local function figure(lin, spec, file)
  local panels = {}
  for _, name in ipairs(lin.metrics) do
    local pts = lin.points[name]
    if #pts.sim > 0 then
      local sc, u = metric_unit(spec.metrics[name])
      local x, y, lo, hi = {}, {}, math.huge, -math.huge
      for i = 1, #pts.sim do
        x[i], y[i] = pts.sim[i] * sc, pts.pred[i] * sc
        lo, hi = math.min(lo, x[i], y[i]), math.max(hi, x[i], y[i])
      end
      local pad = (hi - lo) * 0.05 + 1e-3
      lo, hi = lo - pad, hi + pad
      local e = lin.errors[name]
      panels[#panels + 1] = { title = name, xlabel = ("simulated [%s]"):format(u), ylabel = ("linearized [%s]"):format(u),
        xlim = { lo, hi }, ylim = { lo, hi }, legend = "top left",
        lines = { { x = { lo, hi }, y = { lo, hi }, label = "linearized = simulated", color = "#7f7f7f", style = 2 },
                  { x = x, y = y, label = ("%d runs, R² %s"):format(#x, e.r2 and ("%.3f"):format(e.r2) or "—"),
                    color = "#1f77b4", symbol = 17 } } }
    end
  end
  if #panels == 0 then return nil end
  return plot.figure { file = file, width = 600 * #panels, height = 600, cols = #panels, rows = 1,
    title = "Linearized against simulated metrics", panels = panels }
end

local function pct(x) return ("%.1f %%"):format(100 * x) end

-- linearized.report(rep, lin, spec, dir, sampled): the section "Linearized
-- yield" of the Monte Carlo's report rep (nanostage.report; its figure
-- linearized.png in dir) beside the sampled yields (mc.run's result.yield);
-- lin a result of linearized.gradients (evaluated) or a note {why | error}
function M.report(rep, lin, spec, dir, sampled)
  api.arg("linearized.report", 1, "rep", rep, REPORT)
  api.arg("linearized.report", 2, "lin", lin, NOTE)
  api.arg("linearized.report", 3, "spec", spec, SPEC)
  api.arg("linearized.report", 4, "dir", dir, "string")
  api.arg("linearized.report", 5, "sampled", sampled, YIELDS)
  rep:section "Linearized yield"
  if lin.kind ~= "linearized" then
    rep:para(("Not computed: %s."):format(lin.error or lin.why))
    return
  end
  rep:para(("The first-order model of each metric part at the nominal design, m ≈ m0 + Σ_k g_k (p_k − p_k0), with "
    .. "the metric's reduce and the specifications applied to its predictions: on the %d designs of the sample and on "
    .. "%d draws of the linear model (%s, seed %s, the same distributions and groups). Gradients by CVODES forward "
    .. "sensitivities (%d run with every such parameter) or by central differences of full runs (%d runs); %.0f s "
    .. "of wall time for the gradients. The model "
    .. "is a tangent: it fails where a metric is not smooth in the parameters (a max or |·| over signals switching "
    .. "sides is handled by the reduce, a touch-down or a settling threshold is not) and where the tolerances reach "
    .. "beyond the metric's linear range — the error table says when."):format(
      sampled[1] and sampled[1].total or 0, lin.large_n, lin.large_method, tostring(lin.large_seed),
      lin.runs.sensitivity, lin.runs.fd, lin.wall_s or 0))
  local yrow = {}
  for si, y in ipairs(lin.yield) do
    local s = sampled[si]
    local cell = ("%s [%s, %s]"):format(pct(s.yield), pct(s.lo), pct(s.hi))
    if y.why then yrow[#yrow + 1] = { y.spec, cell, "—", "—", y.why }
    else
      yrow[#yrow + 1] = { y.spec, cell, ("%s (%d / %d)"):format(pct(y.same), y.same_pass, y.designs),
        ("%s [%s, %s]"):format(pct(y.large), pct(y.lo), pct(y.hi)), ("%d of %d"):format(y.agree, y.runs) }
    end
  end
  rep:table({ "specification", "sampled yield [95 %]", "linearized, same designs", ("linearized, %d draws [95 %%]")
    :format(lin.large_n), "same verdict as the run" }, yrow)

  -- the gradients with their methods
  local cols, head = {}, { "parameter", "method" }
  for _, name in ipairs(lin.metrics) do
    for _, q in ipairs(lin.parts[name]) do
      local seen = false
      for _, c in ipairs(cols) do seen = seen or c.key == q.key end
      if not seen then
        cols[#cols + 1] = { key = q.key, q = q, m = spec.metrics[name] }
        head[#head + 1] = analysis.label(q.key)
      end
    end
  end
  local grow, srow = {}, {}
  for _, e in ipairs(lin.params) do
    local ps, pu = param_unit(e.p)
    local method = e.method == "CVODES" and "CVODES"
      or ("central FD, h = %.4g %s"):format(e.h * ps, pu)
    local row = { ("`%s` [per %s]"):format(e.path, pu), method }
    local sh = { "`" .. e.path .. "`", ("%.4g %s"):format(e.sd * ps, pu) }
    for _, c in ipairs(cols) do
      local sc = metric_unit(c.m)
      row[#row + 1] = ("%+.4g"):format(c.q.g[e.path] * sc / ps)
      sh[#sh + 1] = ("%+.3g (%.0f %%)"):format(c.q.g[e.path] * e.sd * sc, 100 * lin.shares[c.key][e.path])
    end
    grow[#grow + 1], srow[#srow + 1] = row, sh
  end
  local m0 = { "nominal m0", "" }
  for _, c in ipairs(cols) do
    local sc = metric_unit(c.m)
    m0[#m0 + 1] = ("%.4g"):format(c.q.m0 * sc)
  end
  grow[#grow + 1] = m0
  rep:para("Gradients at the nominal design (nm or nrad per the parameter's unit):")
  rep:table(head, grow)
  local fdwhy = {}
  for _, e in ipairs(lin.params) do
    if e.method == "FD" then fdwhy[#fdwhy + 1] = ("`%s`: %s"):format(e.path, e.why or "") end
  end
  if #fdwhy > 0 then rep:para("By differences, not CVODES: " .. table.concat(fdwhy, "; ") .. ".") end
  local shead = { "parameter", "σ" }
  for i = 3, #head do shead[i] = head[i] end
  rep:para("The linear contributions: σ_k · g_k (nm or nrad) and its share of the linear model's variance Σ (σ_k g_k)² "
    .. "(the parameters taken as independent):")
  rep:table(shead, srow)

  local erow = {}
  for _, name in ipairs(spec.metric_names) do
    local e = lin.errors[name]
    if e then
      local sc, u = metric_unit(spec.metrics[name])
      erow[#erow + 1] = { name, e.n, ("%.3g %s"):format(e.max * sc, u), ("%.3g %s"):format(e.rms * sc, u),
        ("%.3g %s"):format((e.spread or 0) * sc, u), e.r2 and ("%.4f"):format(e.r2) or "—" }
    elseif lin.skipped[name] then
      erow[#erow + 1] = { name, "—", "—", "—", "—", "not linearized: " .. lin.skipped[name] }
    end
  end
  rep:para("The linearization error over the sample runs (linearized − simulated); R² = 1 − Σ(sim − lin)²/Σ(sim − "
    .. "mean)²: near 1 the linear model explains the spread, far below it the linearized yield is not to be trusted.")
  rep:table({ "metric", "runs", "max |error|", "rms error", "std of the metric", "R²" }, erow)
  if figure(lin, spec, dir .. "/linearized.png") then
    rep:figure("linearized.png", "Each sample run's metric as linearized at the nominal design against its simulated "
      .. "value; dashed: equality.")
  end
end

return M
