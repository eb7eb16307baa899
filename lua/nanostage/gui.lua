-- `nanostage gui`: the design GUI's server (docs/GUI.md). A loopback HTTP
-- server (core.httpd) answers the browser's JSON API; every computation
-- (simulate, modes, study) runs in a worker process (fork, as the sweeps do),
-- so a failing run never takes the server down. Security by construction:
--   * 127.0.0.1 only; a random per-start token on every request (403 without);
--     Host and Origin must name this server (DNS rebinding);
--   * request bodies bounded (413) and parsed as JSON data only: the browser
--     never sends code; stage edits become a YAML file checked by `check`;
--   * files are named by id (library kind + name, run id + file name), never
--     by path; every file read resolves (realpath) inside the library or the
--     run directories; writes go to the user library only.
local core = require "nanostage.core"
local json = require "nanostage.json"
local library = require "nanostage.library"
local template = require "nanostage.template"

local M = {}

local MAX_BODY = 256 * 1024            -- bytes of a request body
local NAME = "^[%a][%w_]*$"            -- stage names the editor saves
local ID = "^[%w_%-]+$"                -- library names, run ids
local VALUE = "^[%w %.%+%-/_,%[%]\128-\255]*$" -- a scalar or flow list as YAML reads it
local FILES = { ["timeseries.csv"] = true, ["summary.json"] = true } -- a simulation's downloads
local MIME = { html = "text/html; charset=utf-8", js = "text/javascript; charset=utf-8",
               css = "text/css; charset=utf-8", json = "application/json", png = "image/png",
               svg = "image/svg+xml", csv = "text/csv", md = "text/markdown; charset=utf-8",
               txt = "text/plain; charset=utf-8" }

local S -- the server's state (one server per process)

local function read_file(path)
  local f = io.open(path, "rb")
  if not f then return nil end
  local s = f:read "a"
  f:close()
  return s
end

local function reply(status, obj)
  return status, { ["Content-Type"] = "application/json", ["Cache-Control"] = "no-store" }, json.encode(obj)
end
local function refuse(status, msg) return reply(status, { error = msg }) end

-- the request's JSON object, or nil
local function body_of(req)
  local ok, b = pcall(json.decode, req.body)
  return ok and type(b) == "table" and not b[1] and b or nil
end

-- path is inside one of the roots (after resolving symlinks, . and ..)
local function inside(path, roots)
  local real = core.fs_realpath(path)
  if not real then return false end
  for _, r in ipairs(roots) do
    local rr = core.fs_realpath(r)
    if rr and real:sub(1, #rr + 1) == rr .. "/" then return real end
  end
  return false
end

local function library_roots() return { library.root() .. "/library", S.userdir } end

-- the library as the GUI sees it: the bundled tree and the user directory
local function refresh_library()
  library.reset()
  library.add_path(S.userdir)
  template.register_kinds()
end

-- --- the library screen ---------------------------------------------------

local function base_chain(kind, name)
  local idx, chain, seen = library.index(), {}, {}
  while name and idx[kind] and idx[kind][name] and not seen[name] do
    seen[name] = true
    chain[#chain + 1] = name
    name = idx[kind][name].doc.base
  end
  return chain
end

local function api_library()
  local idx, out = library.index(), {}
  local user = core.fs_realpath(S.userdir) or S.userdir
  for kind, entries in pairs(idx) do
    local list = {}
    for name, e in pairs(entries) do
      local real = core.fs_realpath(e.file) or e.file
      list[#list + 1] = { name = name, base = e.doc.base, template = e.doc.template,
                          user = real:sub(1, #user + 1) == user .. "/" }
    end
    table.sort(list, function(a, b) return a.name < b.name end)
    out[kind] = list
  end
  return reply(200, { kinds = out, templates = template.list(), userdir = S.userdir })
end

local function entry_of(args)
  local kind, name = args.kind, args.name
  if type(kind) ~= "string" or not kind:match(ID) or type(name) ~= "string" or not name:match(ID) then
    return nil, 400, "kind and name must be plain names"
  end
  local idx = library.index()
  local e = idx[kind] and idx[kind][name]
  if not e then return nil, 404, ("no %s '%s' in the library"):format(kind, name) end
  local real = inside(e.file, library_roots())
  if not real then return nil, 403, "the entry's file is outside the library directories" end
  return e, real
end

local function api_entry(req)
  local e, real, msg = entry_of(req.args)
  if not e then return refuse(real, msg) end
  local problems, valid = library.check { real }
  require("nanostage.stage").check_builds(valid, problems) -- as `nanostage check` does
  return reply(200, { kind = e.doc.kind, name = e.doc.name, file = e.file, yaml = read_file(real),
                      sources = e.doc.sources or e.doc.source, base_chain = base_chain(e.doc.kind, e.doc.name),
                      problems = problems, ok = #problems == 0 })
end

-- --- the stage editor ------------------------------------------------------

-- a raw YAML value as the form shows it: "5 mm", "0.015", "[1 kg.m2, 2 kg.m2]"
local function show(v)
  if type(v) == "table" then
    local parts = {}
    for i, x in ipairs(v) do parts[i] = show(x) end
    return "[" .. table.concat(parts, ", ") .. "]"
  elseif type(v) == "number" then
    return ("%.17g"):format(v):gsub("^(-?%d+%.%d-)0+$", "%1")
  end
  return tostring(v)
end

local function is_list(t) return type(t) == "table" and (#t > 0 or next(t) == nil) end

local function flatten(t, prefix, out)
  for k, v in pairs(t) do
    local p = prefix == "" and k or prefix .. "." .. k
    if type(v) == "table" and not is_list(v) then flatten(v, p, out) else out[p] = show(v) end
  end
  return out
end

local function api_stage(req)
  local name = req.args.name
  if type(name) ~= "string" or not name:match(ID) then return refuse(400, "name must be a plain name") end
  local ok, raw = pcall(library.get, "stage", name)
  if not ok then return refuse(404, tostring(raw)) end
  return reply(200, { name = name, template = raw.template, values = flatten(raw.params or {}, "", {}),
                      base_chain = base_chain("stage", name) })
end

-- the YAML text of an edited stage and the line of each changed path; or nil, problems
local function stage_yaml(b)
  local problems = {}
  if type(b) ~= "table" then return nil, { { message = "expected a JSON object" } } end
  if type(b.name) ~= "string" or not b.name:match(NAME) or #b.name > 64 then
    problems[#problems + 1] = { path = "name", message = "name: a letter, then letters, digits or '_' (at most 64)" }
  end
  local parent = b.base or b.template
  if type(parent) ~= "string" or not parent:match(ID) then
    problems[#problems + 1] = { path = "base", message = "base: the stage (or template) the new stage starts from" }
  end
  if b.changes ~= nil and type(b.changes) ~= "table" then
    problems[#problems + 1] = { path = "changes", message = "changes: expected an object {path: value}" }
  end
  local tree = {}
  for path, v in pairs(type(b.changes) == "table" and b.changes or {}) do
    if type(path) ~= "string" or not path:match "^[%a_][%w_]*[%w_.]*$" or path:find "%.%." or path:find "%.$" then
      problems[#problems + 1] = { path = tostring(path), message = ("%s: not a parameter path"):format(tostring(path)) }
    elseif type(v) ~= "string" and type(v) ~= "number" and type(v) ~= "boolean" then
      problems[#problems + 1] = { path = path, message = ("%s: expected a value as text (e.g. '5 mm')"):format(path) }
    elseif type(v) == "string" and (not v:match(VALUE) or #v > 200) then
      problems[#problems + 1] = { path = path, message = ("%s: '%s' is not a value (a number with its unit, a name or a [list])"):format(path, v) }
    elseif v ~= "" then
      local t, parts = tree, {}
      for part in path:gmatch "[^.]+" do parts[#parts + 1] = part end
      for i = 1, #parts - 1 do
        if type(t[parts[i]]) ~= "table" then t[parts[i]] = {} end
        t = t[parts[i]]
      end
      t[parts[#parts]] = { value = tostring(v), path = path }
    end
  end
  if #problems > 0 then return nil, problems end
  local idx = library.index()
  local is_stage = b.base and idx.stage and idx.stage[b.base]
  local lines = { "# written by nanostage gui", "kind: stage", "name: " .. b.name,
                  is_stage and ("base: " .. b.base) or ("template: " .. parent), "params:" }
  local at = {}
  local function emit(t, indent)
    local keys = {}
    for k in pairs(t) do keys[#keys + 1] = k end
    table.sort(keys)
    for _, k in ipairs(keys) do
      local v = t[k]
      if v.value then
        lines[#lines + 1] = ("%s%s: %s"):format(indent, k, v.value)
        at[#lines] = v.path
      else
        lines[#lines + 1] = indent .. k .. ":"
        emit(v, indent .. "  ")
      end
    end
  end
  emit(tree, "  ")
  if lines[#lines] == "params:" then lines[#lines] = "params: {}" end
  return table.concat(lines, "\n") .. "\n", at
end

-- checks the edited stage with `check`'s code; returns text, problems
-- ({path, message} each: the field the problem is on, when one is)
local function check_stage(b)
  local text, at = stage_yaml(b)
  if not text then return nil, at end
  local dir = S.rundir .. "/check"
  core.fs_mkdir_p(dir)
  local file = dir .. "/" .. b.name .. ".yaml"
  local ok, err = core.fs_write_atomic(file, text)
  if not ok then error(err, 0) end
  local problems, found, valid = {}, library.check { file }
  require("nanostage.stage").check_builds(valid, found) -- as `nanostage check` does
  for _, p in ipairs(found) do
    local line, msg = p:match "^[^:]*:(%d+):%d+: (.*)$"
    local path = line and at[tonumber(line)]
    if not path and msg then path = msg:match "^params%.([%w_.]+):" end
    problems[#problems + 1] = { path = path, message = msg or p }
  end
  os.remove(file)
  return text, problems
end

local function api_check(req)
  local b = body_of(req)
  if not b then return refuse(400, "expected a JSON object {name, base, changes}") end
  local text, problems = check_stage(b)
  return reply(200, { ok = text ~= nil and #problems == 0, yaml = text, problems = problems })
end

local function api_save(req)
  local b = body_of(req)
  if not b then return refuse(400, "expected a JSON object {name, base, changes, overwrite}") end
  local text, problems = check_stage(b)
  if not text or #problems > 0 then return reply(422, { ok = false, problems = problems }) end
  local idx = library.index()
  local e = idx.stage and idx.stage[b.name]
  local file = S.userdir .. "/stages/" .. b.name .. ".yaml"
  if e and not inside(e.file, { S.userdir }) then
    return reply(409, { ok = false, error = ("'%s' is a bundled stage; choose another name"):format(b.name) })
  end
  if core.fs_exists(file) and b.overwrite ~= true then
    return reply(409, { ok = false, exists = true, error = ("'%s' exists in %s; confirm to overwrite"):format(b.name, S.userdir) })
  end
  local ok, err = core.fs_mkdir_p(S.userdir .. "/stages")
  if ok then ok, err = core.fs_write_atomic(file, text) end
  if not ok then return refuse(500, err) end
  refresh_library()
  return reply(200, { ok = true, name = b.name, file = file })
end

-- --- jobs: simulate, modes, study in worker processes -------------------------

-- what a worker does for each kind of job; each writes into dir and returns a
-- result table (stored as result.json)
local work = {}

local function progress(dir, what)
  core.fs_write_atomic(dir .. "/progress.json", json.encode { stage = what, t = core.proc_clock() })
end

function work.simulate(job, dir)
  local ns = require "nanostage"
  local sweep = require "nanostage.sweep"
  progress(dir, "compile, equilibrium and transient")
  local r = ns.stage(job.target):simulate() -- as `nanostage simulate` does: the same messages
  progress(dir, "metrics and files")
  r:write(dir)
  local header, rows = r:table_rows()
  local t = r:column "t"
  local series = { phases = sweep.phase_intervals(t, r:column "phase"), signals = {} }
  for _, n in ipairs(r:signals()) do
    if n:match "^e_" then
      local col = r:column(n)
      local lo, hi = math.huge, -math.huge
      for i = 1, #col do lo, hi = math.min(lo, col[i]), math.max(hi, col[i]) end
      -- the figures' rule: a signal whose range is below the floor is a note, not a curve
      local note = require("nanostage.plot").floor_note(n, lo, hi)
      local tt, vv = sweep.envelope(t, col, 2000)
      local scale, unit = require("nanostage.run").display(n)
      for i = 1, #vv do vv[i] = vv[i] * scale end
      series.signals[#series.signals + 1] = { name = n, unit = unit, t = tt, v = vv, note = note }
    end
  end
  return { stage = job.target, header = header, rows = rows, text = r:table(), series = series,
           equilibrium = r:equilibrium_report(), stats = r:stats(), line = r:stats_line() }
end

function work.modes(job, dir)
  local modes = require "nanostage.modes"
  progress(dir, "modes and frequency responses")
  local res = modes.analyze(job.target, {})
  modes.write(dir, res)
  local frf = {}
  for _, r in ipairs(res.frf) do
    local outs = {}
    for i, o in ipairs(r.outputs) do outs[i] = { name = o, unit = r.units[i], mag = r[o].magnitude } end
    frf[#frf + 1] = { actuator = r.actuator, f = r.freqs, outputs = outs }
  end
  return { stage = res.stage, table = modes.table(res.modes), frf = frf }
end

function work.study(job, dir)
  local study = require "nanostage.study"
  local s
  for _, x in ipairs(study.find()) do if x.id == job.target then s = x end end
  if not s then error(("no study '%s' in examples/studies"):format(job.target), 0) end
  progress(dir, "running " .. s.id .. (job.quick and " (quick)" or ""))
  study.options = { quick = job.quick, output = dir, workers = 1 }
  require("nanostage").options.output = dir
  local chunk, msg = loadfile(s.file, "t")
  if not chunk then error(msg, 0) end
  chunk()
  return { study = s.id, report = read_file(dir .. "/report.md") }
end

local function job_dir(id) return S.rundir .. "/jobs/" .. id end

-- starts queued jobs while fewer than max_runs run
local function start_jobs()
  while S.running < S.max_runs and #S.queue > 0 do
    local job = table.remove(S.queue, 1)
    local dir = job_dir(job.id)
    core.fs_mkdir_p(dir)
    local pid, err = core.proc_fork(function()
      core.httpd_after_fork()
      local okw, res = pcall(work[job.kind], job, dir)
      if not okw then error(tostring(res), 0) end -- the pipe carries text: the error object's message
      local ok, werr = core.fs_write_atomic(dir .. "/result.json", json.encode(res))
      if not ok then error(werr, 0) end
      return 0
    end)
    if not pid then
      job.state, job.message = "failed", err
    else
      job.pid, job.state, job.started = pid, "running", core.proc_clock()
      S.running = S.running + 1
      S.pids[pid] = job
    end
  end
end

-- reaps finished workers (no zombies), records their outcome
local function reap()
  while true do
    local pid, how, code, msg = core.proc_wait(nil, true)
    if not pid then break end
    local job = S.pids[pid]
    if job then
      S.pids[pid], S.running = nil, S.running - 1
      job.wall = core.proc_clock() - job.started
      if job.state == "cancelled" then
        -- stays cancelled
      elseif how == "exit" and code == 0 then
        job.state = "done"
      else
        job.state = "failed"
        job.message = msg or (how == "signal" and ("the worker ended on signal %d"):format(code)
                              or ("the worker exited with status %d"):format(code))
      end
    end
  end
  start_jobs()
end

local function job_view(job)
  local p = job.state == "running" and json.decode(read_file(job_dir(job.id) .. "/progress.json") or "null")
  return { id = job.id, kind = job.kind, target = job.target, state = job.state, message = job.message,
           progress = type(p) == "table" and p.stage or nil, wall = job.wall,
           elapsed = job.started and ((job.wall or (core.proc_clock() - job.started))) or 0 }
end

local function api_start(req)
  local b = body_of(req)
  if not b then return refuse(400, "expected a JSON object {kind, target}") end
  if not work[b.kind] then return refuse(400, "kind: expected simulate, modes or study") end
  if type(b.target) ~= "string" or not b.target:match(ID) then return refuse(400, "target: expected a plain name") end
  if b.kind ~= "study" then
    local idx = library.index()
    if not (idx.stage and idx.stage[b.target]) then return refuse(404, ("no stage '%s' in the library"):format(b.target)) end
  end
  S.seq = S.seq + 1
  local id = ("%s-%d"):format(b.kind, S.seq)
  local job = { id = id, kind = b.kind, target = b.target, quick = b.quick == true, state = "queued" }
  S.jobs[id], S.order[#S.order + 1] = job, id
  S.queue[#S.queue + 1] = job
  start_jobs()
  return reply(200, job_view(job))
end

local function job_of(args)
  local id = args.id
  if type(id) ~= "string" or not id:match(ID) then return nil, 400, "id: expected a job id" end
  local job = S.jobs[id]
  if not job then return nil, 404, ("no job '%s'"):format(id) end
  return job
end

local function api_jobs()
  local out = {}
  for _, id in ipairs(S.order) do out[#out + 1] = job_view(S.jobs[id]) end
  return reply(200, { jobs = out, max_runs = S.max_runs })
end

local function api_cancel(req)
  local job, st, msg = job_of(body_of(req) or {})
  if not job then return refuse(st, msg) end
  if job.state == "queued" then
    for i, j in ipairs(S.queue) do if j == job then table.remove(S.queue, i) break end end
    job.state = "cancelled"
  elseif job.state == "running" then
    job.state = "cancelled"
    core.proc_kill(job.pid, "TERM")
  end
  return reply(200, job_view(job))
end

-- server-sent events: the job's state whenever it changes, then "done"
local function api_events(req)
  local job, st, msg = job_of(req.args)
  if not job then return refuse(st, msg) end
  local last, beat, ended = nil, core.proc_clock(), false
  return 200, { ["Content-Type"] = "text/event-stream", ["Cache-Control"] = "no-store" }, function()
    if ended then return nil end
    local v = job_view(job)
    v.elapsed = nil
    local text = json.encode(v)
    if text ~= last then
      last, beat = text, core.proc_clock()
      local final = v.state == "done" or v.state == "failed" or v.state == "cancelled"
      ended = final
      return ("event: %s\ndata: %s\n\n"):format(final and "end" or "progress", text)
    end
    if core.proc_clock() - beat > 10 then beat = core.proc_clock() return ": alive\n\n" end
    return ""
  end
end

local function api_result(req)
  local job, st, msg = job_of(req.args)
  if not job then return refuse(st, msg) end
  if job.state ~= "done" then return reply(409, job_view(job)) end
  local text = read_file(job_dir(job.id) .. "/result.json")
  return 200, { ["Content-Type"] = "application/json" }, text
end

local function api_file(req)
  local job, st, msg = job_of(req.args)
  if not job then return refuse(st, msg) end
  local name = req.args.name
  local mime = type(name) == "string" and name:match "^[%w_%-]+%.(%a+)$" and MIME[name:match "%.(%a+)$"]
  if job.kind == "simulate" and not FILES[name] then mime = nil end
  if not mime then return refuse(400, "name: a file of the job's directory (e.g. timeseries.csv)") end
  local real = inside(job_dir(job.id) .. "/" .. name, { S.rundir })
  if not real then return refuse(404, ("no file '%s' in job %s"):format(name, job.id)) end
  local headers = { ["Content-Type"] = mime, ["Cache-Control"] = "no-store" }
  if req.args.download then headers["Content-Disposition"] = ('attachment; filename="%s"'):format(name) end
  return 200, headers, read_file(real)
end

-- compare: the phase tables of 2 to 4 finished simulations and their
-- differences from the first
local function api_compare(req)
  local ids = {}
  for id in tostring(req.args.ids or ""):gmatch "[^,]+" do ids[#ids + 1] = id end
  if #ids < 2 or #ids > 4 then return refuse(400, "ids: two to four simulation ids, comma-separated") end
  local runs = {}
  for i, id in ipairs(ids) do
    local job, st, msg = job_of { id = id }
    if not job then return refuse(st, msg) end
    if job.kind ~= "simulate" or job.state ~= "done" then return refuse(409, ("job %s is not a finished simulation"):format(id)) end
    local r = json.decode(read_file(job_dir(id) .. "/result.json"))
    runs[i] = { id = id, stage = r.stage, header = r.header, rows = r.rows, series = r.series }
  end
  local diff = {}
  for k = 2, #runs do
    local d = {}
    for i, row in ipairs(runs[k].rows) do
      local base = runs[1].rows[i]
      local out = { row[1] }
      for j = 2, #row do
        local a, b = tonumber(row[j]), base and tonumber(base[j])
        out[j] = (a and b) and ("%.4f"):format(a - b) or "-"
      end
      d[i] = out
    end
    diff[#diff + 1] = { id = runs[k].id, stage = runs[k].stage, rows = d }
  end
  return reply(200, { runs = runs, diff = diff })
end

-- --- bearings: load and stiffness against the gap -------------------------------

local function api_bearing(req)
  local bearings = require "nanostage.bearings"
  local name = req.args.name
  if type(name) ~= "string" or not name:match(ID) then return refuse(400, "name must be a plain name") end
  local ok, b = pcall(library.load, "bearing", name)
  if not ok then return refuse(404, tostring(b)) end
  local aero = require("nanostage.components").template "bearing"
  local load = aero.load(b)
  local lo, hi = 2e-6, 20e-6
  if b.valid then lo, hi = b.valid[1], b.valid[2] end
  local out = { name = name, model = b.model, h_min = b.h_min, damping = b.damping, valid = b.valid,
                gap = {}, load = {}, stiffness = {} }
  local function curve(l, g, f, k)
    for i = 0, 200 do
      local h = lo + (hi - lo) * i / 200
      local fi, ki = core.load_eval(l, h)
      g[#g + 1], f[#f + 1], k[#k + 1] = h, fi, ki
    end
  end
  curve(load, out.gap, out.load, out.stiffness)
  local hp, kp = bearings.peak_stiffness(load, lo, hi)
  out.peak = { gap = hp, stiffness = kp, load = (core.load_eval(load, hp)) }
  if b.model == "linear" then out.rated = { gap = b.linear.hr, load = b.linear.f0, stiffness = b.linear.k0 } end
  if b.model == "table" then
    local fit, ferr = bearings.fit(b)
    out.points = { gap = b.table.h, load = b.table.F }
    if fit then
      local fl = { kind = "richards", a = fit.a, b = fit.b, c = fit.c, d = fit.d, h_unit = fit.h_unit }
      out.fit = { a = fit.a, b = fit.b, c = fit.c, d = fit.d, rms = fit.rms_residual, max = fit.max_residual,
                  residual = {}, load = {} }
      for i, h in ipairs(b.table.h) do out.fit.residual[i] = b.table.F[i] - (core.load_eval(fl, h)) end
      for _, h in ipairs(out.gap) do out.fit.load[#out.fit.load + 1] = (core.load_eval(fl, h)) end
    else
      out.fit = { error = ferr }
    end
  end
  return reply(200, out)
end

-- --- the page, the spec, routing ----------------------------------------------

local function gui_root() return library.root() .. "/lua/gui" end

local function asset(name)
  if type(name) ~= "string" or not name:match "^[%w_%-]+%.%a+$" and not name:match "^vendor/[%w_%-%.]+%.%a+$" then
    return nil
  end
  if name:find "%.%." then return nil end
  return inside(gui_root() .. "/" .. name, { gui_root() })
end

local function api_spec()
  local dir = library.root() .. "/gui-spec"
  local screens, forms = {}, {}
  for _, n in ipairs(core.fs_list(dir .. "/screens") or {}) do
    if n:match "%.json$" then screens[#screens + 1] = json.decode(read_file(dir .. "/screens/" .. n)) end
  end
  table.sort(screens, function(a, b) return (a.order or 99) < (b.order or 99) end)
  for _, n in ipairs(core.fs_list(dir .. "/forms") or {}) do
    local t = n:match "^(.-)%.json$"
    if t then forms[t] = json.decode(read_file(dir .. "/forms/" .. n)) end
  end
  local studies = {}
  for _, s in ipairs(require("nanostage.study").find()) do studies[#studies + 1] = s.id end
  return reply(200, { screens = screens, forms = forms, studies = studies })
end

local routes = {
  ["GET /api/spec"] = api_spec,
  ["GET /api/library"] = api_library,
  ["GET /api/entry"] = api_entry,
  ["GET /api/stage"] = api_stage,
  ["POST /api/check"] = api_check,
  ["POST /api/save"] = api_save,
  ["POST /api/jobs"] = api_start,
  ["GET /api/jobs"] = api_jobs,
  ["POST /api/cancel"] = api_cancel,
  ["GET /api/events"] = api_events,
  ["GET /api/result"] = api_result,
  ["GET /api/file"] = api_file,
  ["GET /api/compare"] = api_compare,
  ["GET /api/bearing"] = api_bearing,
}

-- the request's token, Host and Origin; nil when they are right, else status, message
local function gate(req)
  local h = req.headers
  local hosts = { ["127.0.0.1:" .. S.port] = true, ["localhost:" .. S.port] = true }
  if not hosts[h.host or ""] then return 403, "Host must be 127.0.0.1:" .. S.port end
  if h.origin and not (h.origin:match "^http://(.*)$" and hosts[h.origin:match "^http://(.*)$"]) then
    return 403, "cross-origin request refused"
  end
  local tok = h["x-nanostage-token"] or req.args.token
  if tok ~= S.token then return 403, "missing or wrong token" end
end

local function handle(req)
  local st, msg = gate(req)
  if st then return refuse(st, msg) end
  local key = req.method .. " " .. req.path
  local fn = routes[key]
  if fn then
    if req.method == "POST" and not (req.headers["content-type"] or ""):match "^application/json" then
      return refuse(415, "POST bodies must be application/json")
    end
    local ok, status, headers, body = pcall(fn, req)
    if not ok then
      if tostring(status):match "interrupted" then error(status, 0) end
      return refuse(400, tostring(status))
    end
    return status, headers, body
  end
  if req.method ~= "GET" then return refuse(405, "method not allowed") end
  if req.path == "/" or req.path == "/index.html" then
    local page = read_file(gui_root() .. "/index.html"):gsub("{{TOKEN}}", S.token)
    return 200, { ["Content-Type"] = MIME.html, ["Cache-Control"] = "no-store",
                  ["Content-Security-Policy"] = "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'" }, page
  end
  local name = req.path:match "^/assets/(.+)$"
  local real = asset(name)
  if real then
    return 200, { ["Content-Type"] = MIME[real:match "%.(%a+)$"] or "application/octet-stream" }, read_file(real)
  end
  return refuse(404, "not found")
end

local function default_userdir()
  local xdg = os.getenv "XDG_DATA_HOME"
  local home = os.getenv "HOME" or "."
  return (xdg and xdg ~= "" and xdg or home .. "/.local/share") .. "/nanostage/library"
end

-- gui.main(args) -> exit status: `nanostage gui [--port N] [--library DIR]
-- [--runs DIR] [--max-runs N] [--open]`; serves until Ctrl-C, then ends its workers
function M.main(args)
  local opt, i = { port = "8470" }, 1
  while i <= #args do
    local a = args[i]
    local k = a:match "^%-%-([%w-]+)$"
    if k == "open" then opt.open = true; i = i + 1
    elseif (k == "port" or k == "library" or k == "runs" or k == "max-runs") and args[i + 1] then
      opt[k] = args[i + 1]; i = i + 2
    else
      error(("gui: unexpected argument '%s' (nanostage gui [--port N] [--library DIR] [--open])"):format(a), 0)
    end
  end
  local port = tonumber(opt.port)
  if not port or port % 1 ~= 0 or port < 0 or port > 65535 then error("gui: --port expects 0..65535", 0) end
  local max_runs = tonumber(opt["max-runs"] or core.proc_nproc())
  if not max_runs or max_runs < 1 or max_runs % 1 ~= 0 then error("gui: --max-runs expects a whole number >= 1", 0) end
  S = { token = core.httpd_token(), userdir = opt.library or default_userdir(), jobs = {}, order = {},
        queue = {}, pids = {}, running = 0, seq = 0, max_runs = max_runs }
  S.rundir = opt.runs or ((os.getenv "TMPDIR" or "/tmp") .. ("/nanostage-gui.%d"):format(core.proc_getpid()))
  for _, d in ipairs { S.userdir, S.rundir .. "/jobs" } do
    local ok, err = core.fs_mkdir_p(d)
    if not ok then error("gui: " .. err, 0) end
  end
  refresh_library()
  local srv, err = core.httpd { handler = handle, port = port, max_body = MAX_BODY }
  if not srv then error("gui: " .. err, 0) end
  S.port = srv:port()
  local url = ("http://127.0.0.1:%d/?token=%s"):format(S.port, S.token)
  io.stdout:write(("nanostage gui: %s\n  user library: %s\n  runs: %s\n  Ctrl-C stops the server\n")
    :format(url, S.userdir, S.rundir))
  io.stdout:flush()
  if opt.open then os.execute(("xdg-open '%s' >/dev/null 2>&1 &"):format(url)) end
  local ok, e = pcall(function()
    while true do
      srv:step(50)
      reap()
    end
  end)
  core.proc_stop_workers()
  srv:close()
  if not ok and not tostring(e):match "interrupted" then error(e, 0) end
  io.stdout:write "nanostage gui: stopped\n"
  return 0
end

return M
