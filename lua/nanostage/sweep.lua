-- Parameter sweeps and variant comparisons on one stage: every case runs in
-- its own worker process (fork), writes its result atomically into the sweep
-- directory and is recorded in the manifest, so a re-run skips what is done.
--   local sweep = require "nanostage.sweep"
--   local r = sweep.one(stage, "drive.y.dx", { "0 mm", "5 mm", "10 mm" }, { dir = "out/sw" })
--   for _, c in ipairs(r.cases) do print(c.label, c.metrics.e_x.St.maxabs) end
local core = require "nanostage.core"
local json = require "nanostage.json"
local analysis = require "nanostage.analysis"
local errors = require "nanostage.errors"

local M = {}

-- the format of the sweep manifest (docs/RESULTS.md)
M.FORMAT = "nanostage-sweep/2"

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

-- runs one case in this process and returns its result table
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

-- the hash that identifies a case's computation, and the SI values it sets
local function case_hash(stage, case, opts)
  local s = stage:copy()
  local si = {}
  for _, kv in ipairs(case.set) do
    s:set(kv[1], kv[2])
    local v = s:get(kv[1])
    if type(v) == "number" then si[kv[1]] = v end
  end
  return si, core.hash(json.encode {
    model = s:description(), simulate = opts.simulate or {}, metrics = opts.metrics or {},
    series = opts.series or false, points = opts.series_points or 1500, tag = opts.tag or "",
  })
end

local function default_dir()
  local base = os.getenv "TMPDIR" or "/tmp"
  return ("%s/nanostage-sweep.%d.%d"):format(base, core.proc_getpid(), math.floor(core.proc_clock() * 1e3))
end

-- sweep.run(stage, cases, opts) -> result. cases = {{label = "...", set =
-- {{path, value}, ...}, values = {path = value}}, ...}. opts:
--   dir        the sweep directory (manifest.json, cases/<id>.json, results.csv,
--              .lock); default a fresh temporary directory
--   workers    worker processes (default: the number of cores; 0 = run in
--              this process, no isolation)
--   simulate   options of stage:simulate (trajectory, integrator, tol_scale, ...)
--   metrics    options of analysis.metrics (slit, speed, settle_window)
--   series     true or a list of signals: keep envelope-decimated time series
--   extract    function(run, stage, case) -> extra data stored with the case
--   prepare    function(stage, case): a last change to the case's stage copy
--   progress   show the progress line (default: stderr is a terminal)
--   stop_after stop (as if interrupted) after this many newly computed cases
--   name       the label of the progress line
--   csv        the CSV's file name in dir (default results.csv); sweeps that
--              share a directory share its finished cases
--   tolerate   a case that fails is a result too (in `failed`), not an error
-- result = {dir, csv, cases = {case results in the order given}, failed =
-- {{label, index, message, error}}, computed = n, reused = n, interrupted =
-- bool}. Cases with identical models run once. A failed case (a touch-down,
-- a divergence, a bad value) is listed in failed with its position in cases
-- (index) and its error object (nanostage.errors; message = error.msg) and is
-- not in result.cases. Without opts.tolerate a failure raises, after the
-- other cases are done and recorded, an error object whose `failed` field is
-- that list. Raises when another sweep holds the directory.
function M.run(stage, cases, opts)
  opts = opts or {}
  local dir = opts.dir or default_dir()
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

  -- case ids from their computation's hash; identical cases share one
  local order, jobs, by_hash, sis = {}, {}, {}, {}
  for i, c in ipairs(cases) do
    local si, h = case_hash(stage, c, opts)
    order[i], sis[i] = h, si
    if not by_hash[h] then
      by_hash[h] = { id = h, label = c.label, set = c.set, values = c.values }
      jobs[#jobs + 1] = by_hash[h]
    end
  end

  -- the manifest: cases already finished with this hash, whose file has the
  -- recorded size and SHA-256, are reused (others are computed again)
  local manifest = { format = M.FORMAT, stage = stage.name, cases = {} }
  local mtext = read_file(dir .. "/manifest.json")
  if mtext then
    local m = json.decode(mtext)
    if type(m) == "table" and m.format == M.FORMAT and type(m.cases) == "table" then manifest.cases = m.cases end
  end
  local function save_manifest() write(dir .. "/manifest.json", json.encode(manifest, true) .. "\n") end
  local function case_file(id) return dir .. "/cases/" .. id .. ".json" end
  local function case_done(id)
    local c = manifest.cases[id]
    if type(c) ~= "table" then return false end
    local okd, size, sha = core.fs_digest(case_file(id))
    return okd and size == c.size and sha == c.sha256
  end

  local pending = {}
  local reused = 0
  for _, j in ipairs(jobs) do
    if case_done(j.id) then reused = reused + 1
    else pending[#pending + 1] = j end
  end

  local state = { name = opts.name or "sweep", tty = opts.progress, total = #jobs, done = reused, computed = 0,
                  t0 = core.proc_clock() }
  if state.tty == nil then state.tty = core.proc_isatty(2) end
  local failed, interrupted = {}, false
  local function finished(j, wall)
    local okd, size, sha = core.fs_digest(case_file(j.id))
    if not okd then fail(size, "io") end
    manifest.cases[j.id] = { label = j.label, file = "cases/" .. j.id .. ".json", wall_s = wall, size = size,
                             sha256 = sha }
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
      local okc, res = pcall(run_case, stage, j, opts)
      if okc then
        write(case_file(j.id), json.encode(res) .. "\n")
        finished(j, core.proc_clock() - t0)
      else
        case_error(j, errors.of(res))
      end
    end
  end
  -- one worker process per case: its result written atomically, or its error
  -- object's fields sent back as JSON (core.proc_fork carries a message); a
  -- Ctrl-C or the time limit kills them
  local function worker_error(msg, status)
    local f = type(msg) == "string" and json.decode(msg)
    if type(f) == "table" and type(f.kind) == "string" and type(f.msg) == "string" then return errors.new(f) end
    return errors.new { kind = "solver", msg = msg or ("worker exited with status " .. status) }
  end
  local function in_workers()
    local running, nrun, next_i, started = {}, 0, 1, 0
    while next_i <= #pending or nrun > 0 do
      while nrun < workers and next_i <= #pending and started < limit do
        local j = pending[next_i]
        next_i = next_i + 1
        local pid, ferr = core.proc_fork(function()
          local okc, e = pcall(function() write(case_file(j.id), json.encode(run_case(stage, j, opts)) .. "\n") end)
          if not okc then error(json.encode(errors.fields(errors.of(e))), 0) end
          return 0
        end)
        if not pid then fail(ferr, "io") end
        running[pid] = { job = j, t0 = core.proc_clock() }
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
        elseif how == "exit" then
          case_error(r.job, worker_error(msg, code))
        else
          case_error(r.job, errors.new { kind = "solver", msg = ("worker crashed (signal %d)"):format(code) })
        end
      end
    end
  end
  local okr, rerr = pcall(workers == 0 and in_process or in_workers)
  if not okr then
    core.proc_stop_workers()
    lock:release()
    error(rerr, 0)
  end
  progress(state, true)

  -- the table, always read back from the case files (so a resumed sweep gives the same one)
  local result = { dir = dir, cases = {}, computed = state.computed, reused = reused,
                   interrupted = interrupted, csv = dir .. "/" .. (opts.csv or "results.csv") }
  local loaded = {}
  for i, c in ipairs(cases) do
    local h = order[i]
    if loaded[h] == nil then
      local text = case_done(h) and read_file(case_file(h))
      loaded[h] = text and json.decode(text) or false
    end
    if loaded[h] then
      local r = {}
      for k, v in pairs(loaded[h]) do r[k] = v end
      r.label, r.values, r.si = c.label, c.values, sis[i]
      result.cases[#result.cases + 1] = r
    end
  end
  -- the failed cases by their position in cases (identical cases share the failure)
  local by_job = {}
  for _, f in ipairs(failed) do by_job[f.job] = f end
  result.failed = {}
  for i, c in ipairs(cases) do
    local f = by_job[by_hash[order[i]]]
    if f then result.failed[#result.failed + 1] = { label = c.label, index = i, message = f.message, error = f.error } end
  end
  if #failed > 0 and not opts.tolerate then
    lock:release()
    local lines = {}
    for _, f in ipairs(failed) do lines[#lines + 1] = ("  %s: %s"):format(f.label, f.message) end
    local e = errors.new { kind = failed[1].error.kind, msg = ("sweep: %d of %d cases failed (the others are "
      .. "recorded in %s):\n%s"):format(#failed, #jobs, dir, table.concat(lines, "\n")) }
    e.failed = result.failed
    error(e, 0)
  end
  if not interrupted then M.write_csv(result, result.csv) end
  lock:release()
  return result
end

-- the long-format CSV of a result: one row per case, signal, group and statistic (SI units)
function M.write_csv(result, path)
  local paths, seen = {}, {}
  for _, c in ipairs(result.cases) do
    for k in pairs(c.values or {}) do
      if not seen[k] then paths[#paths + 1], seen[k] = k, true end
    end
  end
  table.sort(paths)
  local head = { "case" }
  for _, p in ipairs(paths) do head[#head + 1] = p end
  for _, h in ipairs { "signal", "group", "stat", "value", "unit" } do head[#head + 1] = h end
  local rows = { table.concat(head, ",") }
  local groups = {}
  for _, g in ipairs(analysis.groups) do groups[#groups + 1] = g end
  for _, g in ipairs(analysis.derived) do groups[#groups + 1] = g end
  local stats = { "min", "max", "maxabs", "p2p", "mean", "std", "rms" }
  local function q(s)
    s = tostring(s)
    if s:find '[,"\n]' then return '"' .. s:gsub('"', '""') .. '"' end
    return s
  end
  for _, c in ipairs(result.cases) do
    local pre = { q(c.label) }
    for _, p in ipairs(paths) do pre[#pre + 1] = q(c.values[p] ~= nil and show(c.values[p]) or "") end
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
