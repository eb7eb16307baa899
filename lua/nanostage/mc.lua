-- The tolerance Monte Carlo (docs/MONTE_CARLO.md; `nanostage mc`): a
-- tolerances file (nanostage.tolerances) sampled up front on this process
-- (nanostage.sampling), its runs through sweep.run (workers, resume), each
-- run's metrics and specifications (nanostage.analysis, nanostage.rule), and
-- the statistics (nanostage.estimators): distributions, the yield with its
-- Wilson interval, SRC and Sobol' indices with bootstrap intervals; written
-- as a report like the studies' (report.md, figures, samples.csv,
-- summary.json) in the output directory.
--   local mc = require "nanostage.mc"
--   local r = mc.run("s5_packaging_tolerances", { n = 16, dir = "out/mc" })
--   print(r.yield[1].yield, r.yield[1].lo, r.yield[1].hi)
local core = require "nanostage.core"
local ns = require "nanostage"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"
local estimators = require "nanostage.estimators"
local json = require "nanostage.json"
local library = require "nanostage.library"
local linearized = require "nanostage.linearized"
local mc_cases = require "nanostage.mc_cases"
local plot = require "nanostage.plot"
local report = require "nanostage.report"
local sampling = require "nanostage.sampling"
local sweep = require "nanostage.sweep"
local tolerances = require "nanostage.tolerances"

local M = {}

-- the metatable of a result of M.run (M.write takes only these)
M.Result = {}

M.FORMAT = "nanostage-mc/1"
M.CONFIDENCE = 0.95
M.BINS = 20

local function fail(msg) error(msg, 0) end

local function write(path, text)
  local ok, err = core.fs_write_atomic(path, text)
  if not ok then fail(err) end
  return path
end

-- M.load(what) -> the validated tolerances component, its file. what: a file
-- (a path with '/' or ending in .yaml/.yml; validated on top of the search
-- path, so it may use the library's stages) or a library name. Raises every
-- problem, one per line, with file:line:col.
function M.load(what)
  require("nanostage.template").register_kinds()
  if type(what) ~= "string" then fail "mc: expected a tolerances file or a library name" end
  if what:find "/" or what:match "%.ya?ml$" then
    if not core.fs_exists(what) or core.fs_isdir(what) then fail(("mc: no tolerances file '%s'"):format(what)) end
    local problems, valid = library.check(what)
    if #problems > 0 then fail(table.concat(problems, "\n")) end
    for _, e in ipairs(valid) do
      if e.kind == "tolerances" then return e.value, e.file end
    end
    local kind = valid[1] and valid[1].kind or "?"
    fail(("%s: kind: expected a tolerances file (kind: tolerances), found kind '%s'"):format(
      valid[1] and valid[1].at or what, kind))
  end
  local v = library.load("tolerances", what)
  return v, library.index().tolerances[what].file
end

-- the text of a distribution, in the parameter's unit
local function dist_text(p)
  local u = p.unit and p.unit ~= "1" and (" " .. p.unit) or ""
  local function q(x) return ("%.4g%s"):format(x, u) end
  if p.dist == "normal" then return ("normal, centre %s, σ %s"):format(q(p.nominal), q(p.sigma))
  elseif p.dist == "uniform" then return ("uniform, %s ± %s"):format(q(p.nominal), q(p.half_width))
  elseif p.dist == "truncated_normal" then
    return ("normal truncated to [%s, %s], centre %s, σ %s"):format(q(p.nominal + p.lower), q(p.nominal + p.upper),
      q(p.nominal), q(p.sigma))
  end
  local vs = {}
  for i, v in ipairs(p.raw_values) do
    vs[i] = tostring(v) .. (p.weights and ("×%g"):format(p.weights[i]) or "")
  end
  return "choice of " .. table.concat(vs, ", ")
end

-- M.run(what, opts) -> result: the Monte Carlo of a tolerances file or
-- library name. opts: n, seed, method, indices, bootstrap (defaults: the
-- file's sampling), dir (the output directory; required), workers (sweep.run's),
-- progress, hdf5 (true: the runs' case table also as HDF5, "series": with
-- their time series; sweep.run's, in DIR/runs). result = {dir, n, method, seed, runs, factors, yield = {{spec, pass,
-- total, yield, lo, hi}}, metrics = {name = {mean, std, ...}}, indices,
-- src, failed, summary (what summary.json holds)}. Raises on a bad file, a
-- missing signal, or a failure of the sweep itself (a failed run is data).
function M.run(what, opts)
  opts = api.options("mc.run", opts, { "n", "seed", "method", "indices", "bootstrap", "dir", "workers", "progress",
                                          "hdf5", "linearized" })
  if opts.linearized ~= nil and type(opts.linearized) ~= "boolean" then
    fail "mc.run: opts.linearized must be true or false"
  end
  if opts.dir ~= nil and type(opts.dir) ~= "string" then fail "mc.run: opts.dir must be a directory name" end
  local t0 = core.proc_clock()
  local v, file = M.load(what)
  local spec, problems = tolerances.resolve(v)
  if #problems > 0 then fail("mc: " .. problems[1][2]) end -- the kind's check reported them with positions
  local smp = spec.sampling
  local n = opts.n or smp.n
  local seed = opts.seed or smp.seed
  local method = opts.method or smp.method
  local indices = opts.indices
  if indices == nil then indices = smp.indices end
  local nboot = opts.bootstrap or smp.bootstrap
  if not (math.type(n) == "integer" and n >= 2) then fail(("mc: -n must be a whole number ≥ 2, got %s"):format(tostring(n))) end
  if not (math.type(seed) == "integer" and seed >= 1 and seed <= 4294967295) then
    fail(("mc: --seed must be a whole number in [1, 4294967295], got %s"):format(tostring(seed)))
  end
  local okm = false
  for _, m in ipairs(tolerances.METHODS) do okm = okm or m == method end
  if not okm then fail(("mc: --method must be one of %s, got '%s'"):format(table.concat(tolerances.METHODS, ", "), tostring(method))) end
  local dir = opts.dir or fail "mc: no output directory (-o DIR)"
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then fail(err) end

  local factors, d = sampling.factors(spec)
  if method == "sobol" and (indices and 2 * d or d) > 40 then
    fail(("mc: GSL's Sobol' sequence has at most 40 dimensions; %d parameters need %d%s (use --method lhs or random)")
      :format(d, indices and 2 * d or d, indices and " with the Saltelli design (A and B)" or ""))
  end
  local A, B = sampling.unit(method, n, d, seed, indices)
  local AB = indices and sampling.saltelli(A, B, factors) or {}
  local libdir = dir .. "/library"
  local cases, design = {}, {}
  local function add(tag, f, j, urow)
    local c, numbers = mc_cases.point(spec, factors, urow, ("%s %d"):format(tag, j), libdir)
    cases[#cases + 1] = c
    design[#design + 1] = { matrix = tag, factor = f, row = j, numbers = numbers, values = c.values }
  end
  for j = 1, n do add("A", nil, j, A[j]) end
  if indices then
    for j = 1, n do add("B", nil, j, B[j]) end
    for fi, f in ipairs(factors) do
      for j = 1, n do add("AB:" .. f.name, fi, j, AB[fi][j]) end
    end
  end
  -- the linearized estimate's nominal design and variants (their components before libdir is searched)
  local plan = opts.linearized ~= false and linearized.prepare(spec, libdir) or nil
  if core.fs_isdir(libdir) then ns.add_path(libdir) end

  local stage = ns.stage(spec.stage)
  local res = sweep.run(stage, cases, { dir = dir .. "/runs", workers = opts.workers, tolerate = true,
    simulate = spec.simulate, name = "mc " .. (spec.name or ""), progress = opts.progress, hdf5 = opts.hdf5 })
  if res.interrupted then fail(("mc: interrupted; the finished runs are kept in %s/runs (run again to resume)"):format(dir)) end
  local by = {}
  local failed_at = {}
  for _, f in ipairs(res.failed) do failed_at[f.index] = f end
  local k = 0
  for i = 1, #cases do
    if not failed_at[i] then k = k + 1 by[i] = res.cases[k] end
  end

  -- every run's metrics and verdicts
  for i, dsg in ipairs(design) do
    dsg.metrics, dsg.parts, dsg.pass = {}, {}, {}
    if by[i] then
      for _, name in ipairs(spec.metric_names) do
        dsg.parts[name] = mc_cases.parts(by[i].metrics, spec.metrics[name])
        dsg.metrics[name] = mc_cases.reduce(spec.metrics[name], dsg.parts[name])
      end
    else
      dsg.error = failed_at[i].message:match "^[^\n]*"
    end
    for si, s in ipairs(spec.specs) do dsg.pass[si] = by[i] ~= nil and mc_cases.meets(s, dsg.metrics) end
  end

  -- the sample: the rows of A (and B) — i.i.d. draws for random, a design for lhs, sobol
  local sample = {}
  for _, dsg in ipairs(design) do
    if dsg.matrix == "A" or dsg.matrix == "B" then sample[#sample + 1] = dsg end
  end
  local result = { dir = dir, n = n, seed = seed, method = method, indices = indices, runs = #cases,
                   factors = factors, spec = spec, file = file, failed = res.failed, yield = {}, metrics = {},
                   src = {}, sobol = {}, computed = res.computed, reused = res.reused, design = design,
                   bootstrap = nboot }
  setmetatable(result, M.Result)
  for si, s in ipairs(spec.specs) do
    local pass = 0
    for _, dsg in ipairs(sample) do if dsg.pass[si] then pass = pass + 1 end end
    local lo, hi = estimators.wilson(pass, #sample, M.CONFIDENCE)
    result.yield[si] = { spec = s.name, pass = pass, total = #sample, yield = pass / #sample, lo = lo, hi = hi }
  end
  for _, name in ipairs(spec.metric_names) do
    local xs = {}
    for _, dsg in ipairs(sample) do if dsg.metrics[name] then xs[#xs + 1] = dsg.metrics[name] end end
    if #xs > 0 then
      local mean, std = estimators.mean_std(xs)
      result.metrics[name] = { n = #xs, mean = mean, std = std, min = estimators.quantile(xs, 0),
        p05 = estimators.quantile(xs, 0.05), p50 = estimators.quantile(xs, 0.5), p95 = estimators.quantile(xs, 0.95),
        max = estimators.quantile(xs, 1), values = xs }
    end
  end

  -- the outputs ranked: each metric and each specification's pass indicator
  local outputs = {}
  for _, name in ipairs(spec.metric_names) do
    outputs[#outputs + 1] = { name = name, get = function(dsg) return dsg.metrics[name] end }
  end
  for si, s in ipairs(spec.specs) do
    outputs[#outputs + 1] = { name = "meets " .. s.name, indicator = true,
      get = function(dsg) return dsg.pass[si] and 1 or 0 end }
  end
  result.outputs = outputs
  local rng = core.rng(seed % 4294967295 + 1) -- the bootstrap's own stream
  for _, o in ipairs(outputs) do
    -- SRC over the sample rows with an output
    local X, y = {}, {}
    for _, dsg in ipairs(sample) do
      local yv = o.get(dsg)
      if yv then
        local row = {}
        for pi, p in ipairs(spec.params) do row[pi] = dsg.numbers[p.path] end
        X[#X + 1], y[#y + 1] = row, yv
      end
    end
    local c, r2 = nil, nil
    if #y > #spec.params + 1 then c, r2 = estimators.src(X, y) end
    result.src[o.name] = { coef = c, r2 = r2 }
    if indices then
      local yA, yB, yAB, rows = {}, {}, {}, {}
      for fi = 1, #factors do yAB[fi] = {} end
      for _, dsg in ipairs(design) do
        local yv = o.get(dsg)
        if dsg.matrix == "A" then yA[dsg.row] = yv
        elseif dsg.matrix == "B" then yB[dsg.row] = yv
        else yAB[dsg.factor][dsg.row] = yv end
      end
      for j = 1, n do
        local all = yA[j] ~= nil and yB[j] ~= nil
        for fi = 1, #factors do all = all and yAB[fi][j] ~= nil end
        if all then rows[#rows + 1] = j end
      end
      local S, T, V = nil, nil, 0
      local slo, shi, tlo, thi = {}, {}, {}, {}
      if #rows >= 2 then
        -- the complete rows only, renumbered 1 .. #rows
        local cA, cB, cAB = {}, {}, {}
        for fi = 1, #factors do cAB[fi] = {} end
        for i, j in ipairs(rows) do
          cA[i], cB[i] = yA[j], yB[j]
          for fi = 1, #factors do cAB[fi][i] = yAB[fi][j] end
        end
        S, T, V = estimators.sobol(cA, cB, cAB)
        if S and nboot > 0 then
          local lo, hi = estimators.bootstrap(#rows, nboot, rng, function(pick)
            local s, t = estimators.sobol(cA, cB, cAB, pick)
            local out = {}
            for fi = 1, #factors do
              out[fi] = s and s[fi] or 0 / 0
              out[#factors + fi] = t and t[fi] or 0 / 0
            end
            return out
          end, M.CONFIDENCE)
          for fi = 1, #factors do
            slo[fi], shi[fi], tlo[fi], thi[fi] = lo[fi], hi[fi], lo[#factors + fi], hi[#factors + fi]
          end
        end
      end
      result.sobol[o.name] = { S = S, T = T, V = V, rows = #rows, S_lo = slo, S_hi = shi, T_lo = tlo, T_hi = thi }
    end
  end
  -- the first-order estimate beside the sampled yield (a failure of it is reported, the sample stands)
  if plan and plan.why then
    result.linearized = { why = plan.why }
  elseif plan then
    local okl, lin = pcall(linearized.gradients, plan, { dir = dir, workers = opts.workers, progress = opts.progress })
    if okl then
      result.linearized = linearized.evaluate(lin, spec, factors, sample, { method = method, seed = seed })
    else
      if tostring(lin) == "interrupted" then
        fail(("mc: interrupted; the finished runs are kept in %s (run again to resume)"):format(dir))
      end
      result.linearized = { error = tostring(lin):match "^[^\n]*" }
    end
  end
  result.wall_s = core.proc_clock() - t0
  M.write(result)
  return result
end

local function num(x) return x == nil and "" or ("%.17g"):format(x) end

-- the display scale and unit of a metric
local function scale_of(m)
  if m.unit == "rad" then return 1e9, "nrad" end
  return 1e9, "nm"
end

-- samples.csv: one row per run: its matrix, row, each parameter (SI, or the
-- choice as written), each metric (SI), each specification's verdict (1/0), the error
local function samples_csv(r)
  local spec = r.spec
  local head = { "run", "matrix", "row" }
  for _, p in ipairs(spec.params) do head[#head + 1] = p.path .. (p.unit and p.unit ~= "1" and (" [" .. p.unit .. "]") or "") end
  for _, name in ipairs(spec.metric_names) do head[#head + 1] = ("%s [%s]"):format(name, spec.metrics[name].unit) end
  for _, s in ipairs(spec.specs) do head[#head + 1] = "meets " .. s.name end
  head[#head + 1] = "error"
  local function q(s)
    s = tostring(s)
    if s:find '[,"\n]' then return '"' .. s:gsub('"', '""') .. '"' end
    return s
  end
  local lines = {}
  for i, h in ipairs(head) do head[i] = q(h) end
  lines[1] = table.concat(head, ",")
  for i, dsg in ipairs(r.design) do
    local row = { i, q(dsg.matrix), dsg.row }
    for _, p in ipairs(spec.params) do
      local v = dsg.values[p.path]
      row[#row + 1] = type(v) == "number" and num(v) or q(v)
    end
    for _, name in ipairs(spec.metric_names) do row[#row + 1] = num(dsg.metrics[name]) end
    for si in ipairs(spec.specs) do row[#row + 1] = dsg.pass[si] and 1 or 0 end
    row[#row + 1] = dsg.error and q(dsg.error) or ""
    lines[#lines + 1] = table.concat(row, ",")
  end
  return table.concat(lines, "\n") .. "\n"
end

-- the summary (summary.json): everything but the wall time, so that one
-- seed and N give the same file with any number of workers
local function summary(r)
  local spec = r.spec
  local fac = {}
  for i, f in ipairs(r.factors) do
    local ps = {}
    for k, p in ipairs(f.params) do ps[k] = p.path end
    fac[i] = { name = f.name, parameters = ps }
  end
  local params = {}
  for i, p in ipairs(spec.params) do params[i] = { path = p.path, dist = dist_text(p), unit = p.unit } end
  local metrics = {}
  for name, m in pairs(r.metrics) do
    metrics[name] = { n = m.n, mean = m.mean, std = m.std, min = m.min, p05 = m.p05, p50 = m.p50, p95 = m.p95, max = m.max,
                      unit = spec.metrics[name].unit }
  end
  local idx = {}
  for _, o in ipairs(r.outputs) do
    local s, src = r.sobol[o.name], r.src[o.name]
    local e = { src = src.coef, r2 = src.r2 }
    if s then
      e.first, e.total, e.variance, e.rows = s.S, s.T, s.V, s.rows
      e.first_ci = { s.S_lo, s.S_hi }
      e.total_ci = { s.T_lo, s.T_hi }
    end
    idx[o.name] = e
  end
  return { format = M.FORMAT, tolerances = spec.name, stage = spec.stage, method = r.method, seed = r.seed, n = r.n,
           runs = r.runs, failed = #r.failed, indices = r.indices, factors = fac, parameters = params,
           yield = r.yield, interval = "Wilson score, 95 %", metrics = metrics, sensitivity = idx,
           bootstrap = "percentile, 95 %", linearized = r.linearized and linearized.summary(r.linearized) or nil }
end

local function ci(lo, hi)
  if lo == nil or hi == nil then return "" end
  return (" [%.2f, %.2f]"):format(lo, hi)
end

-- the histogram of a metric with its specification limits, as PNG
local function histogram(r, name, file)
  local m, st = r.spec.metrics[name], r.metrics[name]
  local scale, unit = scale_of(m)
  local xs = {}
  for i, x in ipairs(st.values) do xs[i] = x * scale end
  local edges, counts = estimators.histogram(xs, M.BINS)
  local lx, ly = {}, {}
  for b = 1, #counts do
    for _, pt in ipairs { { edges[b], 0 }, { edges[b], counts[b] }, { edges[b + 1], counts[b] }, { edges[b + 1], 0 } } do
      lx[#lx + 1], ly[#ly + 1] = pt[1], pt[2]
    end
  end
  local top = 0
  for _, c in ipairs(counts) do top = math.max(top, c) end
  local lines = { { x = lx, y = ly, label = name, color = "#1f77b4", width = 2 } }
  for _, s in ipairs(r.spec.specs) do
    for _, rl in ipairs(s.rules) do
      if rl.metric == name then
        lines[#lines + 1] = { x = { rl.limit * scale, rl.limit * scale }, y = { 0, top * 1.1 + 1 },
          label = ("%s: %s %s"):format(s.name, rl.op, rl.text), color = "#d62728", style = 2, width = 2 }
      end
    end
  end
  return plot.figure { file = file, width = 1000, height = 600,
    title = ("%s: %d runs"):format(name, st.n), panels = { { xlabel = ("%s [%s]"):format(name, unit), ylabel = "runs",
      ylim = { 0, top * 1.1 + 1 }, lines = lines, legend = "top right" } } }
end

-- the first-order and total indices of an output, as PNG bars
local function indices_figure(r, oname, file)
  local s = r.sobol[oname]
  local cats = {}
  for i, f in ipairs(r.factors) do cats[i] = f.name end
  local S, T = {}, {}
  for i = 1, #r.factors do S[i], T[i] = s.S[i], s.T[i] end
  return plot.figure { file = file, width = 1200, height = 600, title = "Sobol' indices: " .. oname,
    panels = { { ylabel = "index", bars = { categories = cats, series = {
      { label = "first order S", values = S, color = "#1f77b4" }, { label = "total T", values = T, color = "#ff7f0e" } } },
      legend = "top right" } } }
end

-- M.write(result): report.md, summary.json, samples.csv and the figures in result.dir
function M.write(r)
  api.arg("mc.write", 1, "r", r, api.is("a result of mc.run", function(v) return getmetatable(v) == M.Result end))
  local spec = r.spec
  local dir = r.dir
  write(dir .. "/samples.csv", samples_csv(r))
  r.summary = summary(r)
  write(dir .. "/summary.json", json.encode(r.summary, true) .. "\n")

  local rep = report.new(("Tolerance Monte Carlo: %s on %s"):format(spec.name, spec.stage))
  rep:section "Setup"
  local nsample = r.indices and 2 * r.n or r.n
  rep:para(("Tolerances `%s` (%s) on the stage `%s`; %s sampling, seed %d, N = %d: %s = %d runs "
    .. "(%d computed here, %d reused from an earlier run), %d of them failed (a failed run meets no specification). "
    .. "Wall time %.0f s."):format(spec.name, r.file, spec.stage, r.method, r.seed, r.n,
    r.indices and ("the Saltelli design A, B and A_B^(f) for %d factors, N (k + 2)"):format(#r.factors) or "the matrix A",
    r.runs, r.computed, r.reused, #r.failed, r.wall_s))
  local prow = {}
  for _, p in ipairs(spec.params) do
    prow[#prow + 1] = { "`" .. p.path .. "`", dist_text(p), spec.in_group[p.path] or "" }
  end
  rep:table({ "parameter", "distribution", "correlated group" }, prow)
  local srow = {}
  for _, s in ipairs(spec.specs) do
    local parts = {}
    for _, rl in ipairs(s.rules) do parts[#parts + 1] = ("%s %s %s"):format(rl.metric, rl.op, rl.text) end
    srow[#srow + 1] = { s.name, table.concat(parts, " and ") }
  end
  local mrow = {}
  for _, name in ipairs(spec.metric_names) do
    local m = spec.metrics[name]
    mrow[#mrow + 1] = { name, ("%s of %s %s.%s"):format(m.reduce, table.concat(m.signals, ", "), m.group, m.stat) }
  end
  rep:table({ "metric", "definition" }, mrow)
  rep:table({ "specification", "a run meets it when" }, srow)

  rep:section "Yield"
  local yrow = {}
  for _, y in ipairs(r.yield) do
    yrow[#yrow + 1] = { y.spec, ("%d / %d"):format(y.pass, y.total), ("%.1f %%"):format(100 * y.yield),
      ("[%.1f %%, %.1f %%]"):format(100 * y.lo, 100 * y.hi) }
  end
  rep:table({ "specification", "runs meeting it", "yield", "95 % interval (Wilson)" }, yrow)
  rep:para(("The yield counts the %d sample runs (the rows of A%s); the interval is the Wilson score interval of a "
    .. "binomial proportion at 95 %%%s."):format(nsample, r.indices and " and B" or "",
    r.method == "random" and "" or (" (for %s points the draws are not independent: the interval is the i.i.d. one, "
      .. "conservative for a stratified design)"):format(r.method)))

  rep:section "Metrics"
  local drow = {}
  for _, name in ipairs(spec.metric_names) do
    local st = r.metrics[name]
    if st then
      local sc, u = scale_of(spec.metrics[name])
      local function f(x) return ("%.2f"):format(x * sc) end
      drow[#drow + 1] = { name .. " [" .. u .. "]", st.n, f(st.mean), f(st.std), f(st.min), f(st.p05), f(st.p50),
        f(st.p95), f(st.max) }
    end
  end
  rep:table({ "metric", "runs", "mean", "std", "min", "5 %", "median", "95 %", "max" }, drow)
  for _, name in ipairs(spec.metric_names) do
    if r.metrics[name] and r.metrics[name].n >= 2 then
      local file = ("hist_%s.png"):format(name)
      histogram(r, name, dir .. "/" .. file)
      rep:figure(file, ("The distribution of %s over the sample runs; dashed: the specification limits."):format(name))
    end
  end

  rep:section "Contributors"
  rep:para("Standardized regression coefficients (SRC_k = b_k σ(x_k)/σ(y), from the least-squares line over the "
    .. "sample runs; R² says how much a linear model explains)"
    .. (r.indices and (", first-order Sobol' indices S (Saltelli 2010) and total indices T (Jansen 1999) from the "
      .. "Saltelli design, with 95 %% percentile-bootstrap intervals (%d resamples of the N rows). A factor with T "
      .. "near 0 does not matter; S ≈ T: it acts alone; T > S: through interactions."):format(
        r.bootstrap) or ".") .. " Ranked by T (by |SRC| without indices).")
  for _, o in ipairs(r.outputs) do
    local s, src = r.sobol[o.name], r.src[o.name]
    rep:subsection(o.name)
    local rows = {}
    for fi, f in ipairs(r.factors) do
      local srcs = {}
      for _, p in ipairs(f.params) do
        for pi, q in ipairs(spec.params) do
          if q == p and src.coef then srcs[#srcs + 1] = ("%.3f"):format(src.coef[pi]) end
        end
      end
      local row = { "`" .. f.name .. "`", #srcs > 0 and table.concat(srcs, ", ") or "—" }
      local key = 0
      if s then
        row[#row + 1] = s.S and (("%.3f"):format(s.S[fi]) .. ci(s.S_lo[fi], s.S_hi[fi])) or "—"
        row[#row + 1] = s.T and (("%.3f"):format(s.T[fi]) .. ci(s.T_lo[fi], s.T_hi[fi])) or "—"
        key = s.T and s.T[fi] or 0
      else
        for _, p in ipairs(f.params) do
          for pi, q in ipairs(spec.params) do
            if q == p and src.coef then key = math.max(key, math.abs(src.coef[pi])) end
          end
        end
      end
      rows[#rows + 1] = { row = row, key = key, i = fi }
    end
    table.sort(rows, function(a, b) if a.key ~= b.key then return a.key > b.key end return a.i < b.i end)
    local out = {}
    for i, x in ipairs(rows) do out[i] = x.row end
    local head = { "factor", "SRC" }
    if s then head[3], head[4] = "first order S [95 %]", "total T [95 %]" end
    rep:table(head, out)
    local notes = {}
    notes[#notes + 1] = src.r2 and ("R² of the linear fit %.3f."):format(src.r2)
      or "No linear fit (a constant output or too few runs)."
    if s then
      notes[#notes + 1] = s.S and ("%d of %d rows used; variance %.4g."):format(s.rows, r.n, s.V)
        or "The output does not vary over the design: no indices."
    end
    rep:para(table.concat(notes, " "))
    if s and s.S and o.indicator then
      local file = ("indices_%s.png"):format(o.name:gsub("[^%w]+", "_"))
      indices_figure(r, o.name, dir .. "/" .. file)
      rep:figure(file, ("First-order and total Sobol' indices of %s."):format(o.name))
    end
  end

  if r.linearized then linearized.report(rep, r.linearized, spec, dir, r.yield) end

  rep:section "Data"
  rep:para("- `samples.csv`: every run (matrix A, B or A_B^(factor), its row), the parameter values in SI, the "
    .. "metrics in SI, whether it meets each specification, the error of a failed run.\n"
    .. "- `summary.json`: the yields with their intervals, the metrics' statistics, SRC, the Sobol' indices with their "
    .. "intervals (the same for any number of workers).\n"
    .. "- `runs/`: the sweep of the runs (manifest, one file per run, `results.csv`; a second call resumes).\n"
    .. "- `library/`: the derived components of parameters sampled inside a library reference.\n"
    .. "- `linearized/runs/`: the runs of the linearized estimate's central differences (and its nominal run "
    .. "without CVODES); `linearized.png`: the linearized against the simulated metrics.")
  rep:write(dir)
  return dir .. "/report.md"
end

return M
