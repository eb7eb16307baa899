-- Parameter sweeps and variant comparisons on one stage: every case runs in
-- its own worker process (fork), or on a worker rank of an mpirun job
-- (nanostage.cluster), writes its result atomically into the sweep directory
-- and is recorded in the manifest, so a re-run skips what is done. Time
-- series go to an HDF5 file per case, not into the case's JSON.
--   local sweep = require "nanostage.sweep"
--   local r = sweep.one(stage, "drive.y.dx", { "0 mm", "5 mm", "10 mm" }, { dir = "out/sw" })
--   for _, c in ipairs(r.cases) do print(c.label, c.metrics.e_x.St.maxabs) end
local core = require "nanostage.core"
local json = require "nanostage.json"
local analysis = require "nanostage.analysis"
local errors = require "nanostage.errors"
local cluster = require "nanostage.cluster"

local M = {}

-- the format of the sweep manifest (docs/RESULTS.md)
M.FORMAT = "nanostage-sweep/3"
-- the format of a case's series file and of a sweep's HDF5 file (docs/RESULTS.md)
M.SERIES_FORMAT = "nanostage-case-series/1"
M.H5_FORMAT = "nanostage-sweep-h5/1"

-- raises an error object (nanostage.errors) of kind (default "input")
local function fail(msg, kind) errors.raise { kind = kind or "input", msg = msg } end

local function read_file(path)
  local f = io.open(path, "r")
  if not f then return nil end
  local s = f:read "a"
  f:close()
  return s
end

local function write(path, text)
  local ok, err = core.fs_write_atomic(path, text)
  if not ok then fail(err, "io") end
end

-- a value for labels and CSV: strings as given, numbers with %.6g
local function show(v)
  if type(v) == "number" then return ("%.6g"):format(v) end
  return tostring(v)
end

-- the envelope of a series decimated to about n points (min and max of each bucket, in time order)
local function envelope(t, x, n)
  local N = #t
  if N <= 2 * n then
    local tt, xx = {}, {}
    for i = 1, N do tt[i], xx[i] = t[i], x[i] end
    return tt, xx
  end
  local tt, xx = {}, {}
  local per = N / n
  for b = 0, n - 1 do
    local i0, i1 = math.floor(b * per) + 1, math.min(N, math.floor((b + 1) * per))
    local lo, hi = i0, i0
    for i = i0, i1 do
      if x[i] < x[lo] then lo = i end
      if x[i] > x[hi] then hi = i end
    end
    local a, c = math.min(lo, hi), math.max(lo, hi)
    tt[#tt + 1], xx[#xx + 1] = t[a], x[a]
    if c ~= a then tt[#tt + 1], xx[#xx + 1] = t[c], x[c] end
  end
  return tt, xx
end
M.envelope = envelope

-- the phase intervals of a run: {{phase, t0, t1}, ...}
local function phase_intervals(t, phase)
  local out, i = {}, 1
  while i <= #t do
    local j = i
    while j < #t and phase[j + 1] == phase[i] do j = j + 1 end
    out[#out + 1] = { phase[i], t[i], t[math.min(j + 1, #t)] }
    i = j + 1
  end
  return out
end
M.phase_intervals = phase_intervals

-- calls the user's callback opts[what](...) and returns its results; a
-- coroutine.yield inside it is an error (a case cannot be suspended: in a
-- worker, the yield would resume the caller's coroutine in the worker)
local function callback(opts, what, ...)
  local co = coroutine.create(opts[what])
  local res = table.pack(coroutine.resume(co, ...))
  if not res[1] then error(res[2], 0) end
  if coroutine.status(co) ~= "dead" then
    fail(("sweep: the %s callback called coroutine.yield; a sweep case cannot be suspended"):format(what))
  end
  return table.unpack(res, 2, res.n)
end

-- runs one case in this process and returns its result table (its series,
-- when opts.series asks for them, in res.series)
local function run_case(stage, case, opts)
  local s = stage:copy()
  for _, kv in ipairs(case.set) do s:set(kv[1], kv[2]) end
  if opts.prepare then callback(opts, "prepare", s, case) end
  local run = s:simulate(opts.simulate or {})
  local si = {}
  for _, kv in ipairs(case.set) do
    local v = s:get(kv[1])
    if type(v) == "number" then si[kv[1]] = v end
  end
  local res = {
    id = case.id, label = case.label, values = case.values, si = si,
    metrics = analysis.metrics(run, opts.metrics),
    equilibrium = run:equilibrium_report(),
  }
  local st = run:stats()
  st.wall_s = nil -- results must not depend on the machine's speed
  res.solver = st
  if opts.series then
    local t = run:column "t"
    local names = opts.series == true and analysis.signals(run) or opts.series
    res.series = { phases = phase_intervals(t, run:column "phase") }
    for _, n in ipairs(names) do
      local tt, xx = envelope(t, run:column(n), opts.series_points or 1500)
      res.series[n] = { t = tt, v = xx }
    end
  end
  if opts.extract then res.extra = callback(opts, "extract", run, s, case) end
  return res
end

-- the phase datasets of a series node: names and their start and end times (s)
local function phase_sets(phases, ds)
  local names, t0, t1 = {}, {}, {}
  for i, p in ipairs(phases or {}) do names[i], t0[i], t1[i] = p[1], p[2], p[3] end
  ds.phase, ds.phase_t0, ds.phase_t1 = { data = names }, { data = t0, attrs = { unit = "s" } },
                                       { data = t1, attrs = { unit = "s" } }
  return ds
end

local function phases_of(d)
  local out = {}
  for i, name in ipairs(d.phase.data) do out[i] = { name, d.phase_t0.data[i], d.phase_t1.data[i] } end
  return out
end

-- the HDF5 tree of a case's time series (docs/RESULTS.md): group series (the
-- envelopes of opts.series: per signal its times t (s) and values v (SI)) and
-- group samples (extra.samples, study.samples: one time vector t, a dataset
-- per signal), each with the phases; numbers compressed
local function case_tree(res, label)
  local node = { attrs = { format = M.SERIES_FORMAT, label = label }, groups = {} }
  if res.series then
    local g = { groups = {}, datasets = phase_sets(res.series.phases, {}) }
    for n, sv in pairs(res.series) do
      if n ~= "phases" then
        g.groups[n] = { datasets = { t = { data = sv.t, compress = true, attrs = { unit = "s" } },
                                     v = { data = sv.v, compress = true, attrs = { unit = analysis.si_unit(n) } } } }
      end
    end
    node.groups.series = g
  end
  local smp = type(res.extra) == "table" and res.extra.samples
  if smp then
    local ds = phase_sets(smp.phases, {})
    for n, v in pairs(smp) do
      if n ~= "phases" then
        ds[n] = { data = v, compress = true, attrs = { unit = n == "t" and "s" or analysis.si_unit(n) } }
      end
    end
    node.groups.samples = { datasets = ds }
  end
  return node
end

-- puts the series and samples of a case's tree back into its result table
local function restore(res, node)
  local g = node.groups.series
  if g then
    res.series = { phases = phases_of(g.datasets) }
    for n, sg in pairs(g.groups) do res.series[n] = { t = sg.datasets.t.data, v = sg.datasets.v.data } end
  end
  g = node.groups.samples
  if g then
    local smp = { phases = phases_of(g.datasets) }
    for n, d in pairs(g.datasets) do
      if not n:find "^phase" then smp[n] = d.data end
    end
    res.extra = type(res.extra) == "table" and res.extra or {}
    res.extra.samples = smp
  end
end

-- writes path atomically with the HDF5 tree node
local function write_h5(path, node)
  local t, err = core.fs_temp(path)
  if not t then fail(err, "io") end
  local ok, _, why = core.h5_write(t:name(), node)
  if not ok then
    t:discard()
    fail(("cannot write '%s': %s"):format(path, why), "io")
  end
  local cok, cerr = t:close()
  if not cok then t:discard() fail(cerr, "io") end
  ok, err = t:commit()
  if not ok then fail(err, "io") end
end

-- computes a case and writes its files: the series (if any) to file's .h5
-- sibling first, then the JSON (whose presence means the case is done)
local function compute_case(stage, j, opts, file)
  local res = run_case(stage, j, opts)
  if res.series or (type(res.extra) == "table" and res.extra.samples) then
    write_h5(file:gsub("%.json$", ".h5"), case_tree(res, j.label))
    res.series = nil
    if type(res.extra) == "table" then res.extra.samples = nil end
  end
  write(file, json.encode(res) .. "\n")
end

-- the error object of a worker process that ended with how, code and message msg
local function worker_error(how, code, msg)
  if how ~= "exit" then return errors.new { kind = "solver", msg = ("worker crashed (signal %d)"):format(code) } end
  local f = type(msg) == "string" and json.decode(msg)
  if type(f) == "table" and type(f.kind) == "string" and type(f.msg) == "string" then return errors.new(f) end
  return errors.new { kind = "solver", msg = msg or ("worker exited with status " .. code) }
end

-- starts a worker process that computes case j into file; returns its pid
local function fork_case(stage, j, opts, file)
  local pid, ferr = core.proc_fork(function()
    local okc, e = pcall(compute_case, stage, j, opts, file)
    if not okc then error(json.encode(errors.fields(errors.of(e))), 0) end
    return 0
  end)
  if not pid then fail(ferr, "io") end
  return pid
end

-- the progress line on a terminal: cases done, elapsed, estimate
local function progress(state, final)
  if not state.tty then return end
  local done, total = state.done, state.total
  local el = core.proc_clock() - state.t0
  local eta = (state.computed > 0 and done < total) and el / state.computed * (total - done) or 0
  local w = 30
  local fill = total > 0 and math.floor(w * done / total) or w
  io.stderr:write(("\r%s [%s%s] %d/%d cases, %ds elapsed, ~%ds left "):format(state.name,
    ("#"):rep(fill), ("."):rep(w - fill), done, total, math.floor(el + 0.5), math.floor(eta + 0.5)))
  if final then io.stderr:write "\n" end
  io.stderr:flush()
end

-- the hash that identifies a case's computation, the SI values it sets and their SI units
local function case_hash(stage, case, opts)
  local s = stage:copy()
  local si, units = {}, {}
  for _, kv in ipairs(case.set) do
    s:set(kv[1], kv[2])
    local v = s:get(kv[1])
    if type(v) == "number" then si[kv[1]], units[kv[1]] = v, s:unit(kv[1]) end
  end
  return si, core.hash(json.encode {
    model = s:description(), simulate = opts.simulate or {}, metrics = opts.metrics or {},
    series = opts.series or false, points = opts.series_points or 1500, tag = opts.tag or "",
  }), units
end

local function default_dir()
  local base = os.getenv "TMPDIR" or "/tmp"
  return ("%s/nanostage-sweep.%d.%d"):format(base, core.proc_getpid(), math.floor(core.proc_clock() * 1e3))
end

-- case_done(dir, manifest, id) -> true when the manifest records case
-- id and its files (the JSON and, if recorded, the series) have their
-- recorded sizes and SHA-256
local function case_done(dir, manifest, id)
  local c = manifest.cases[id]
  if type(c) ~= "table" then return false end
  local okd, size, sha = core.fs_digest(dir .. "/cases/" .. id .. ".json")
  if not (okd and size == c.size and sha == c.sha256) then return false end
  if c.series ~= nil then
    if type(c.series) ~= "table" or type(c.series.file) ~= "string" then return false end
    okd, size, sha = core.fs_digest(dir .. "/" .. c.series.file)
    return okd and size == c.series.size and sha == c.series.sha256
  end
  return true
end

-- the result of a sweep from its directory (sweep.run's last step, on every
-- rank): the cases always read back from their files (so a resumed sweep
-- gives the same table), the failed ones by their position in cases; w =
-- {dir, order, sis, units, jobs, by_hash, failed (as case_error records them, or
-- {index, error fields} from rank 0), computed, reused, interrupted,
-- manifest (read from dir when nil), lock, write (the CSV and HDF5 files)}
local function collect(stage, cases, opts, w)
  local dir = w.dir
  local manifest = w.manifest
  if not manifest then
    local m = json.decode(read_file(dir .. "/manifest.json") or "null")
    manifest = type(m) == "table" and type(m.cases) == "table" and m or { cases = {} }
  end
  local base = (opts.csv or "results.csv"):gsub("%.csv$", "")
  local result = { dir = dir, cases = {}, computed = w.computed, reused = w.reused,
                   interrupted = w.interrupted, csv = dir .. "/" .. base .. ".csv" }
  local loaded = {}
  for i, c in ipairs(cases) do
    local h = w.order[i]
    if loaded[h] == nil then
      local text = case_done(dir, manifest, h) and read_file(dir .. "/cases/" .. h .. ".json")
      loaded[h] = text and json.decode(text) or false
      local sf = loaded[h] and manifest.cases[h].series
      if sf then
        local node, rerr = core.h5_read(dir .. "/" .. sf.file)
        if not node then fail(rerr, "io") end
        restore(loaded[h], node)
      end
    end
    if loaded[h] then
      local r = {}
      for k, v in pairs(loaded[h]) do r[k] = v end
      r.label, r.values, r.si, r.units = c.label, c.values, w.sis[i], w.units[i]
      result.cases[#result.cases + 1] = r
    end
  end
  -- the failed cases by their position in cases (identical cases share the failure)
  local by_job = {}
  for _, f in ipairs(w.failed) do
    if f.job then by_job[f.job] = f
    else
      local e = errors.new(f.error)
      by_job[w.jobs[f.index]] = { label = w.jobs[f.index].label, message = e.msg, error = e }
    end
  end
  local nfailed = 0
  for _ in pairs(by_job) do nfailed = nfailed + 1 end
  result.failed = {}
  for i, c in ipairs(cases) do
    local f = by_job[w.by_hash[w.order[i]]]
    if f then result.failed[#result.failed + 1] = { label = c.label, index = i, message = f.message, error = f.error } end
  end
  if nfailed > 0 and not opts.tolerate then
    if w.lock then w.lock:release() end
    local lines, first = {}, nil
    for _, j in ipairs(w.jobs) do
      local f = by_job[j]
      if f then
        first = first or f
        lines[#lines + 1] = ("  %s: %s"):format(f.label, f.message)
      end
    end
    local e = errors.new { kind = first.error.kind, msg = ("sweep: %d of %d cases failed (the others are "
      .. "recorded in %s):\n%s"):format(nfailed, #w.jobs, dir, table.concat(lines, "\n")) }
    e.failed = result.failed
    error(e, 0)
  end
  if opts.hdf5 then result.h5 = dir .. "/" .. base .. ".h5" end
  if w.write and not w.interrupted then
    M.write_csv(result, result.csv)
    if opts.hdf5 then M.write_h5(result, result.h5, { series = opts.hdf5 == "series", stage = stage.name }) end
  end
  return result
end

-- sweep.run(stage, cases, opts) -> result. cases = {{label = "...", set =
-- {{path, value}, ...}, values = {path = value}}, ...}. opts:
--   dir        the sweep directory (manifest.json, cases/<id>.json and, with
--              series, cases/<id>.h5, results.csv, .lock); default a fresh
--              temporary directory
--   workers    worker processes (default: the number of cores; 0 = run in
--              this process, no isolation); under mpirun the worker ranks
--              compute the cases instead (docs/CLUSTER.md)
--   simulate   options of stage:simulate (trajectory, integrator, tol_scale, ...)
--   metrics    options of analysis.metrics (slit, speed, settle_window)
--   series     true or a list of signals: keep envelope-decimated time series
--              (in cases/<id>.h5; the result's cases have them as c.series)
--   hdf5       true: also write the case table as HDF5 beside the CSV (its
--              name with .h5); "series": with every case's series in it too
--   extract    function(run, stage, case) -> extra data stored with the case
--   prepare    function(stage, case): a last change to the case's stage copy
--   progress   show the progress line (default: stderr is a terminal)
--   stop_after stop (as if interrupted) after this many newly computed cases
--   name       the label of the progress line
--   csv        the CSV's file name in dir (default results.csv); sweeps that
--              share a directory share its finished cases
--   tolerate   a case that fails is a result too (in `failed`), not an error
-- result = {dir, csv, h5 (with opts.hdf5), cases = {case results in the
-- order given}, failed = {{label, index, message, error}}, computed = n,
-- reused = n, interrupted = bool}. A case result has label, values (as
-- given), si (the SI numbers of the paths it sets), units (their SI units),
-- metrics, equilibrium, solver, series and extra. Cases with identical models
-- run once. A failed case (a touch-down,
-- a divergence, a bad value) is listed in failed with its position in cases
-- (index) and its error object (nanostage.errors; message = error.msg) and is
-- not in result.cases. Without opts.tolerate a failure raises, after the
-- other cases are done and recorded, an error object whose `failed` field is
-- that list. Raises when another sweep holds the directory.
function M.run(stage, cases, opts)
  opts = opts or {}
  local seq = cluster.active() and cluster.begin()
  local worker = cluster.worker()
  local dir = opts.dir or default_dir()

  -- case ids from their computation's hash; identical cases share one
  local order, jobs, by_hash, sis, units = {}, {}, {}, {}, {}
  for i, c in ipairs(cases) do
    local si, h, u = case_hash(stage, c, opts)
    order[i], sis[i], units[i] = h, si, u
    if not by_hash[h] then
      by_hash[h] = { id = h, label = c.label, set = c.set, values = c.values, index = #jobs + 1 }
      jobs[#jobs + 1] = by_hash[h]
    end
  end
  -- a worker rank computes what rank 0 hands out, then reads the sweep rank 0 wrote
  if worker then
    local sum = cluster.serve { seq = seq, jobs = jobs, compute = function(j, file)
      local pid = fork_case(stage, j, opts, file)
      local _, how, code, msg = core.proc_wait(pid)
      if how == "exit" and code == 0 and core.fs_exists(file) then return nil end
      return worker_error(how, code, msg)
    end }
    return collect(stage, cases, opts, { dir = sum.dir, order = order, sis = sis, units = units, jobs = jobs,
      by_hash = by_hash, failed = sum.failed, computed = sum.computed, reused = sum.reused,
      interrupted = sum.interrupted, write = false })
  end

  local ok, err = core.fs_mkdir_p(dir .. "/cases")
  if not ok then fail(err, "io") end
  local lock, lerr = core.proc_lock(dir .. "/.lock")
  if not lock then fail(("sweep directory '%s' is in use by another sweep: %s"):format(dir, lerr), "io") end
  if lerr then
    io.stderr:write(("nanostage: sweep directory '%s': taking over its lock from process %d, which ended "
                     .. "without releasing it\n"):format(dir, lerr))
  end
  -- temporaries of writers that died (a SIGKILL mid-write)
  for _, d in ipairs { dir, dir .. "/cases" } do
    ok, err = core.fs_clean_temps(d)
    if not ok then lock:release() fail(err, "io") end
  end

  -- the manifest: cases already finished with this hash, whose files have the
  -- recorded sizes and SHA-256, are reused (others are computed again)
  local manifest = { format = M.FORMAT, stage = stage.name, cases = {} }
  local mtext = read_file(dir .. "/manifest.json")
  if mtext then
    local m = json.decode(mtext)
    if type(m) == "table" and m.format == M.FORMAT and type(m.cases) == "table" then manifest.cases = m.cases end
  end
  local function save_manifest() write(dir .. "/manifest.json", json.encode(manifest, true) .. "\n") end
  local function case_file(id) return dir .. "/cases/" .. id .. ".json" end

  local pending = {}
  local reused = 0
  for _, j in ipairs(jobs) do
    if case_done(dir, manifest, j.id) then reused = reused + 1
    else pending[#pending + 1] = j end
  end

  local state = { name = opts.name or "sweep", tty = opts.progress, total = #jobs, done = reused, computed = 0,
                  t0 = core.proc_clock() }
  if state.tty == nil then state.tty = core.proc_isatty(2) end
  local failed, interrupted = {}, false
  local function finished(j, wall)
    local entry = { label = j.label, file = "cases/" .. j.id .. ".json", wall_s = wall }
    local okd, size, sha = core.fs_digest(case_file(j.id))
    if not okd then fail(size, "io") end
    entry.size, entry.sha256 = size, sha
    local sf = "cases/" .. j.id .. ".h5"
    if core.fs_exists(dir .. "/" .. sf) then
      okd, size, sha = core.fs_digest(dir .. "/" .. sf)
      if not okd then fail(size, "io") end
      entry.series = { file = sf, size = size, sha256 = sha }
    end
    manifest.cases[j.id] = entry
    save_manifest()
    state.done, state.computed = state.done + 1, state.computed + 1
    progress(state)
  end
  local function case_error(j, e)
    failed[#failed + 1] = { label = j.label, message = e.msg, error = e, job = j }
  end

  local workers = opts.workers or core.proc_nproc()
  local limit = opts.stop_after or math.huge
  progress(state)
  local function in_process()
    for _, j in ipairs(pending) do
      if state.computed >= limit then interrupted = true break end
      local t0 = core.proc_clock()
      local okc, res = pcall(compute_case, stage, j, opts, case_file(j.id))
      if okc then finished(j, core.proc_clock() - t0)
      else case_error(j, errors.of(res)) end
    end
  end
  -- one worker process per case: its result written atomically, or its error
  -- object's fields sent back as JSON (core.proc_fork carries a message); a
  -- Ctrl-C or the time limit kills them
  local function in_workers()
    local running, nrun, next_i, started = {}, 0, 1, 0
    while next_i <= #pending or nrun > 0 do
      while nrun < workers and next_i <= #pending and started < limit do
        local j = pending[next_i]
        next_i = next_i + 1
        running[fork_case(stage, j, opts, case_file(j.id))] = { job = j, t0 = core.proc_clock() }
        nrun, started = nrun + 1, started + 1
      end
      if nrun == 0 then
        interrupted = next_i <= #pending
        break
      end
      local pid, how, code, msg = core.proc_wait()
      if not pid then fail "sweep: lost track of the worker processes" end
      local r = running[pid]
      if r then
        running[pid], nrun = nil, nrun - 1
        if how == "exit" and code == 0 and core.fs_exists(case_file(r.job.id)) then
          finished(r.job, core.proc_clock() - r.t0)
        else
          case_error(r.job, worker_error(how, code, msg))
        end
      end
    end
  end
  -- on an mpirun job: the worker ranks compute, rank 0 records
  local function on_ranks()
    local abs = core.fs_realpath(dir) or dir
    interrupted = cluster.distribute { seq = seq, dir = abs, jobs = jobs, pending = pending, limit = limit,
      done = finished, failed = case_error, summary = function()
        local fl = {}
        for _, f in ipairs(failed) do fl[#fl + 1] = { index = f.job.index, error = errors.fields(f.error) } end
        return { dir = abs, failed = fl, computed = state.computed, reused = reused, interrupted = #failed + state.computed < #pending }
      end }
  end
  local okr, rerr = pcall(seq and on_ranks or workers == 0 and in_process or in_workers)
  if not okr then
    core.proc_stop_workers()
    lock:release()
    error(rerr, 0)
  end
  progress(state, true)
  local result = collect(stage, cases, opts, { dir = dir, order = order, sis = sis, units = units, jobs = jobs,
    by_hash = by_hash, failed = failed, computed = state.computed, reused = reused, interrupted = interrupted,
    manifest = manifest, lock = lock, write = true })
  lock:release()
  return result
end

-- the parameter paths of a result's cases (sorted), the set of those that
-- are quantities (an SI number in some case), the phase groups and statistics
local function columns(result)
  local paths, seen, numeric = {}, {}, {}
  for _, c in ipairs(result.cases) do
    for k in pairs(c.values or {}) do
      if not seen[k] then paths[#paths + 1], seen[k] = k, true end
      if c.si and type(c.si[k]) == "number" then numeric[k] = true end
    end
  end
  table.sort(paths)
  local groups = {}
  for _, g in ipairs(analysis.groups) do groups[#groups + 1] = g end
  for _, g in ipairs(analysis.derived) do groups[#groups + 1] = g end
  return paths, groups, { "min", "max", "maxabs", "p2p", "mean", "std", "rms" }, numeric
end

-- a case's parameter p: its SI number and unit, or the value as given (a variant's name) and ""
local function param(c, p)
  local x = c.si and c.si[p]
  if type(x) == "number" then return x, c.units and c.units[p] or "" end
  local v = c.values and c.values[p]
  if v == nil then return nil, "" end
  return show(v), ""
end

-- the long-format CSV of a result: one row per case, signal, group and
-- statistic (SI units); a quantity parameter as two columns, "<path>" (the
-- SI number) and "<path> unit", any other (a variant's name) as one
function M.write_csv(result, path)
  local paths, groups, stats, numeric = columns(result)
  local head = { "case" }
  for _, p in ipairs(paths) do
    head[#head + 1] = p
    if numeric[p] then head[#head + 1] = p .. " unit" end
  end
  for _, h in ipairs { "signal", "group", "stat", "value", "unit" } do head[#head + 1] = h end
  local function q(s)
    s = tostring(s)
    if s:find '[,"\n]' then return '"' .. s:gsub('"', '""') .. '"' end
    return s
  end
  local rows = { table.concat(head, ",") }
  for _, c in ipairs(result.cases) do
    local pre = { q(c.label) }
    for _, p in ipairs(paths) do
      local v, u = param(c, p)
      pre[#pre + 1] = type(v) == "number" and ("%.17g"):format(v) or q(v or "")
      if numeric[p] then pre[#pre + 1] = q(u) end
    end
    local prefix = table.concat(pre, ",")
    for _, s in ipairs(c.metrics._info.signals) do
      local unit = analysis.si_unit(s)
      for _, g in ipairs(groups) do
        local st = c.metrics[s][g]
        if st then
          for _, k in ipairs(stats) do
            if st[k] then rows[#rows + 1] = ("%s,%s,%s,%s,%.17g,%s"):format(prefix, s, g, k, st[k], unit) end
          end
        end
      end
      for k, v in ipairs(c.metrics[s].settle or {}) do
        rows[#rows + 1] = ("%s,%s,settle%d,time,%s,s"):format(prefix, s, k, v and ("%.17g"):format(v) or "")
      end
    end
  end
  write(path, table.concat(rows, "\n") .. "\n")
  return path
end

-- sweep.write_h5(result, path[, o]) -> path: the case table of a result as
-- one HDF5 file (docs/RESULTS.md, "HDF5"): /cases/label, /parameters/<path>
-- (SI numbers, attribute unit; strings for variants), /metrics/<signal>/<group>/<stat>
-- (one number per case, NaN where a case has none; attribute unit) and
-- /metrics/<signal>/settle<k>; with o.series, /series/<NNNNNN> (the cases'
-- series, numbered as in /cases). o.stage names the stage (an attribute).
-- Written atomically; the same result gives the same bytes.
function M.write_h5(result, path, o)
  o = o or {}
  local paths, groups, stats = columns(result)
  local n = #result.cases
  local labels = {}
  for i, c in ipairs(result.cases) do labels[i] = c.label end
  local root = { attrs = { format = M.H5_FORMAT, cases = n, stage = o.stage }, groups = {
    cases = { datasets = { label = { data = labels } } }, parameters = { datasets = {} }, metrics = { groups = {} } } }
  for _, p in ipairs(paths) do
    local data, unit, numeric = {}, nil, true
    for i, c in ipairs(result.cases) do
      local v, u = param(c, p)
      data[i] = v
      if type(v) == "string" then numeric = false end
      if type(v) == "number" then unit = u end
    end
    for i = 1, n do
      if numeric then data[i] = data[i] or false -- NaN
      else data[i] = data[i] ~= nil and tostring(data[i]) or "" end
    end
    root.groups.parameters.datasets[p] = { data = data, attrs = { unit = numeric and unit or nil } }
  end
  local mg = root.groups.metrics.groups
  for i, c in ipairs(result.cases) do
    for _, s in ipairs(c.metrics._info.signals) do
      local unit = analysis.si_unit(s)
      mg[s] = mg[s] or { groups = {}, datasets = {} }
      for _, g in ipairs(groups) do
        local st = c.metrics[s][g]
        if st then
          mg[s].groups[g] = mg[s].groups[g] or { datasets = {} }
          local ds = mg[s].groups[g].datasets
          for _, k in ipairs(stats) do
            if st[k] then
              ds[k] = ds[k] or { data = {}, attrs = { unit = unit } }
              ds[k].data[i] = st[k]
            end
          end
        end
      end
      for k, v in ipairs(c.metrics[s].settle or {}) do
        local name = "settle" .. k
        mg[s].datasets[name] = mg[s].datasets[name] or { data = {}, attrs = { unit = "s" } }
        mg[s].datasets[name].data[i] = v or nil
      end
    end
  end
  -- a case without a value leaves a hole: NaN (h5_write writes nil as NaN), the array padded to n
  local function pad(node)
    for _, d in pairs(node.datasets or {}) do
      for i = 1, n do if d.data[i] == nil then d.data[i] = false end end
    end
    for _, g in pairs(node.groups or {}) do pad(g) end
  end
  pad(root.groups.metrics)
  if o.series then
    local sg = { groups = {} }
    for i, c in ipairs(result.cases) do
      if c.series or (type(c.extra) == "table" and c.extra.samples) then
        sg.groups[("%06d"):format(i)] = case_tree(c, c.label)
      end
    end
    root.groups.series = sg
  end
  write_h5(path, root)
  return path
end

-- sweep.one(stage, path, values, opts) -> result: one parameter over values
-- (numbers in SI or strings with units); each case has values = {[path] = v}
function M.one(stage, path, values, opts)
  if type(path) ~= "string" then fail "sweep.one: bad argument #2 (parameter path expected)" end
  if type(values) ~= "table" or #values == 0 then fail "sweep.one: bad argument #3 (a non-empty list of values expected)" end
  local cases = {}
  for i, v in ipairs(values) do
    cases[i] = { label = path .. " = " .. show(v), set = { { path, v } }, values = { [path] = v } }
  end
  return M.run(stage, cases, opts)
end

-- sweep.grid(stage, {path = values, ...}, opts) -> result: every combination
-- (paths in sorted order, the last varying fastest)
function M.grid(stage, axes, opts)
  if type(axes) ~= "table" then fail "sweep.grid: bad argument #2 ({path = values, ...} expected)" end
  local paths = {}
  for p, vs in pairs(axes) do
    if type(vs) ~= "table" or #vs == 0 then fail(("sweep.grid: '%s' needs a non-empty list of values"):format(tostring(p))) end
    paths[#paths + 1] = p
  end
  table.sort(paths)
  local cases = { { label = "", set = {}, values = {} } }
  for _, p in ipairs(paths) do
    local nxt = {}
    for _, c in ipairs(cases) do
      for _, v in ipairs(axes[p]) do
        local set, values = { table.unpack(c.set) }, {}
        for k, x in pairs(c.values) do values[k] = x end
        set[#set + 1], values[p] = { p, v }, v
        nxt[#nxt + 1] = { label = (c.label == "" and "" or c.label .. ", ") .. p .. " = " .. show(v), set = set,
                          values = values }
      end
    end
    cases = nxt
  end
  return M.run(stage, cases, opts)
end

-- sweep.compare(stage, {name = {path = value, ...}, ...} | {{name, {path =
-- value}}, ...}, opts) -> result: named variants (labels are the names; in
-- sorted order for the map form); every variant has the same trajectory and
-- seeds as the stage
function M.compare(stage, variants, opts)
  if type(variants) ~= "table" then fail "sweep.compare: bad argument #2 ({name = {path = value}} expected)" end
  local list = {}
  if #variants > 0 then
    for _, v in ipairs(variants) do list[#list + 1] = { v[1], v[2] or {} } end
  else
    local names = {}
    for n in pairs(variants) do names[#names + 1] = n end
    table.sort(names)
    for _, n in ipairs(names) do list[#list + 1] = { n, variants[n] } end
  end
  local cases = {}
  for i, v in ipairs(list) do
    local set, paths = {}, {}
    for p in pairs(v[2]) do paths[#paths + 1] = p end
    table.sort(paths)
    for _, p in ipairs(paths) do set[#set + 1] = { p, v[2][p] } end
    cases[i] = { label = v[1], set = set, values = { variant = v[1] } }
  end
  return M.run(stage, cases, opts)
end

return M
