-- A simulated run: equilibrium, transient, metrics, and the run directory
-- (timeseries.csv, summary.json) written atomically.
local core = require "nanostage.core"
local json = require "nanostage.json"
local analysis = require "nanostage.analysis"
local api = require "nanostage.api"
local errors = require "nanostage.errors"

local M = {}
local Run = {}

local MODEL = api.is("a model (core.model, stage:compile())", function(v)
  return type(v) == "userdata" and (getmetatable(v) or {}).__name == "nanostage.model"
end)
Run.__index = Run

-- the motion errors every model has (analysis.motions); a run's signals()
-- adds its sensors' columns: readings (channel names), measured DOFs m_*,
-- measurement errors e_m*
M.signals = analysis.motions
M.groups = analysis.groups

-- unit of a column in files, and its display scale/unit in tables
local function file_unit(c)
  if c == "t" then return "s" elseif c == "phase" then return nil
  elseif c:match "^F_" then return "N" elseif c == "u_thz" then return "N.m" elseif c:match "^u_" then return "N" end
  return analysis.si_unit(c)
end
function M.display(c)
  api.arg("run.display", 1, "c", c, "string")
  return analysis.unit(c)
end

-- simulate(stage, opts) -> run; opts: trajectory (library name), integrator,
-- tol_scale (multiplies every tolerance), sample_rate (Hz), sensitivity (the
-- parameters of nanostage.sensitivity: the run carries their forward
-- sensitivities, run.core:sensitivity...), state (true: record the full
-- state, run.core:state), stream (a directory: the run writes its result set
-- there as it runs, timeseries.csv sample by sample, and keeps no series:
-- its metrics, settling times and summary are accumulated on the fly; for
-- long runs, whose series would not fit in memory). Raises an error
-- object (nanostage.errors: the kernel's kind, code, what, t; the message
-- "stage 'NAME': ...") when the equilibrium or the run fails.
local SIMULATE_OPTIONS = { "integrator", "sample_rate", "sensitivity", "state", "stream", "tol_scale", "trajectory" }
function M.simulate(stage, opts)
  -- a stage by what it does (run sits below nanostage.stage: no require of it here)
  if type(stage) ~= "table" or type(stage.compile) ~= "function" or type(stage.copy) ~= "function" then
    error(("run.simulate: bad argument #1 'stage' (expected a stage, got %s)"):format(type(stage)), 2)
  end
  opts = api.options("stage:simulate", opts, SIMULATE_OPTIONS)
  if opts.tol_scale ~= nil and not (type(opts.tol_scale) == "number" and opts.tol_scale > 0 and opts.tol_scale < math.huge) then
    error(("stage:simulate: tol_scale must be a finite number > 0, got %s"):format(api.excerpt(opts.tol_scale)), 2)
  end
  local s = stage
  if opts.trajectory or opts.integrator or opts.tol_scale or opts.sample_rate then
    s = stage:copy()
    if opts.trajectory then s:set("trajectory", opts.trajectory) end
    if opts.integrator then s:set("solver.integrator", opts.integrator) end
    if opts.sample_rate then s:set("solver.sample_rate", opts.sample_rate) end
    if opts.tol_scale then
      for _, k in ipairs { "rtol", "atol_pos", "atol_ang", "atol_vel", "atol_omega" } do
        s:set_si("solver." .. k, s:get("solver." .. k) * opts.tol_scale)
      end
    end
  end
  api.arg("stage:simulate", 1, "opts.state", opts.state, "boolean", true)
  api.arg("stage:simulate", 1, "opts.stream", opts.stream, "string", true)
  local run = M.from_model(s:compile(), s.name, s.template_name, opts.sensitivity,
                           { state = opts.state, stream = opts.stream })
  run.stage = s
  return run
end

-- the hash of a model's description (summary.json's model_hash, the manifest's run)
local function model_hash(desc) return core.hash(json.encode(desc)) end

-- the default settling windows of run:settling (the servo's, else 10 nm and
-- 10 nrad), and the window of a signal among them
local function settle_windows(desc)
  local sv = desc.servo or {}
  return { x = sv.settle_window or 1e-8, thz = sv.settle_window_angle or 1e-8 }
end
local function step_window(name, win) return name:match "thz$" and win.thz or win.x end
-- |F| at or above this counts as at a motor's force limit
local function at_limit(limit) return limit * (1 - 1e-9) end

-- the header of timeseries.csv: each column with its unit
local function csv_header(cols)
  local header = {}
  for i, c in ipairs(cols) do
    local u = file_unit(c)
    header[i] = u and (c .. " [" .. u .. "]") or c
  end
  return header
end

-- runs the transient of model from eq with the kernel's options o, raising
-- the kernel's error object
local function transient(model, name, eq, sensitivity, o)
  local okp, r = pcall(model.simulate, model, eq.x, sensitivity, o)
  if not okp then errors.raise { kind = "input", msg = ("stage '%s': %s"):format(name, tostring(r)) } end
  local ok, msg, kind, code, what, t = r:ok()
  if not ok then error(errors.kernel(("stage '%s': "):format(name), msg, kind, code, what, t), 0) end
  return r
end

-- a streamed run: its result set written to dir as it runs (results.write:
-- the CSV's temporary filled sample by sample, then the summary), the
-- windows of its metrics and settling times fixed before it starts
local function stream_run(model, name, template_name, eq, dir)
  local desc = model:description()
  local window, _, wlen, wang = analysis.metric_windows(nil, model:scan_speed())
  local win = settle_windows(desc)
  local limit = {}
  for _, e in ipairs(desc.elements) do
    if e.kind == "actuator" and e.limit and e.limit > 0 then limit["F_" .. e.name] = at_limit(e.limit) end
  end
  local function setup(cols)
    local settle, step, above = {}, {}, {}
    for i, c in ipairs(cols) do
      settle[i] = analysis.is_angle(c) and wang or wlen
      step[i] = step_window(c, win)
      above[i] = limit[c] or math.huge
    end
    return csv_header(cols), settle, step, above
  end
  local run
  require("nanostage.results").write(dir, {
    { "timeseries.csv", function(temp)
      local r = transient(model, name, eq, nil, { stream = { temp = temp, setup = setup, window_s = window,
        step_fs = (desc.settings or {}).sample_rate or 1e4 } })
      run = setmetatable({ name = name, template_name = template_name, model = model, eq = eq, core = r,
                           streamed = dir }, Run)
      return true
    end },
    { "summary.json", function(temp) return temp:write(json.encode(run:summary(), true) .. "\n") end },
  }, { run = model_hash(desc), stage = name })
  return run
end

-- from_model(model, name, template[, sensitivity[, record]]) -> run of a
-- compiled model (e.g. loaded from a dump): equilibrium, then the transient
-- (with the sensitivities of the parameters given); record = {state = true:
-- the full state too; stream = dir: a streamed run (simulate's opts.stream)};
-- raises the kernel's error object (errors.kernel)
function M.from_model(model, name, template_name, sensitivity, record)
  api.arg("run.from_model", 1, "model", model, MODEL)
  api.arg("run.from_model", 5, "record", record, "table", true)
  record = record or {}
  local eq, msg, kind, code, what, t = model:equilibrium()
  if not eq then error(errors.kernel(("stage '%s': "):format(name), msg, kind, code, what, t), 0) end
  if record.stream then return stream_run(model, name, template_name, eq, record.stream) end
  local r = transient(model, name, eq, sensitivity, record.state and { state = true } or nil)
  return setmetatable({ name = name, template_name = template_name, model = model, eq = eq, core = r }, Run)
end

-- run:signals() -> the motion errors, then the sensor columns of the run (the
-- channels' readings, the measured DOFs m_* and the measurement errors e_m*)
function Run:signals()
  if not self._signals then
    local sig, fixed = {}, { t = true, phase = true, x = true, y = true }
    for _, n in ipairs(M.signals) do sig[#sig + 1], fixed[n] = n, true end
    for _, c in ipairs(self.core:columns()) do
      if not fixed[c] and not c:match "^F_" and not c:match "^u_" then sig[#sig + 1] = c end
    end
    self._signals = sig
  end
  return self._signals
end

-- run:measurement_errors() -> the e_m* signals (empty without a solver)
function Run:measurement_errors()
  local out = {}
  for _, n in ipairs(self:signals()) do
    if n:match "^e_m" then out[#out + 1] = n end
  end
  return out
end

-- run:metrics() -> {signal = {group = {n, min, max, maxabs, p2p, mean, std, rms}}} in SI
function Run:metrics()
  if not self._metrics then self._metrics = self.core:metrics(self:signals()) end
  return self._metrics
end

function Run:column(name) return self.core:column(name) end
function Run:columns() return self.core:columns() end
function Run:stats() return self.core:stats() end

-- the equilibrium report for files: gaps in m, forces in N, stiffness in N/m;
-- "pads" are the elements whose report has a gap (a kind's report
-- capability, not its name)
function Run:equilibrium_report()
  local pads = {}
  for _, e in ipairs(self.eq.elements) do
    if e.gap then pads[#pads + 1] = { name = e.name, gap = e.gap, force = e.force, stiffness = e.stiffness } end
  end
  local sb = {}
  for i, n in ipairs(M.signals) do sb[n] = self.eq.errors[i] end
  for _, n in ipairs(self:signals()) do
    if self.eq.values and self.eq.values[n] ~= nil then sb[n] = self.eq.values[n] end
  end
  return { residual = self.eq.residual, iterations = self.eq.iterations, hold_x = self.eq.hold_x,
           hold_y = self.eq.hold_y, pads = pads, sb = sb }
end

-- run:settling([windows]) -> {window = {x, thz}, steps = {{t_end, e_x, e_y,
-- e_thz, te_*...}}}: for each step move, the time after its end at which the
-- signal enters its window (m for x, y; rad for θz) and stays there until the
-- next move (or the end); false when it never settles in that interval. The
-- windows come from the servo (settle_window, settle_window_angle), default
-- 10 nm and 10 nrad.
function Run:settling(win)
  api.arg("run:settling", 1, "windows", win, "table", true)
  if self._settling and not win then return self._settling end
  win = win or settle_windows(self.model:description())
  for _, k in ipairs { "x", "thz" } do
    if not (type(win[k]) == "number" and win[k] >= 0 and win[k] < math.huge) then
      error(("run:settling: windows.%s must be a finite number >= 0 (m or rad), got %s"):format(k, api.excerpt(win[k])), 2)
    end
  end
  local names = { "e_x", "e_y", "e_thz" }
  local have = {}
  for _, c in ipairs(self:columns()) do have[c] = true end
  for _, c in ipairs { "te_x", "te_y", "te_thz" } do if have[c] then names[#names + 1] = c end end
  local windows = {}
  for i, nm in ipairs(names) do windows[i] = step_window(nm, win) end
  local fs = (self.model:description().settings or {}).sample_rate or 1e4
  local steps = self.core:step_settling(names, windows, fs)
  local out = { window = win, steps = steps }
  self._settling = out
  return out
end

-- run:servo_report() -> nil (open loop) or the servo's gains as compiled and,
-- per motor with a force limit, the limit, the largest |F| and the fraction
-- of samples at the limit
function Run:servo_report()
  local sv = self.model:servo()
  if not sv then return nil end
  local sat = {}
  local n = self:stats().samples
  for _, e in ipairs(self.model:description().elements) do
    if e.kind == "actuator" then
      local c = "F_" .. e.name
      local at = e.limit and e.limit > 0 and self.core:count_above(c, at_limit(e.limit)) or 0
      sat[e.name] = { limit = e.limit, max_abs = self.core:metrics({ c })[c].AL.maxabs or 0,
                      saturated_fraction = at / n }
    end
  end
  sv.motors = sat
  return sv
end

-- run:summary() -> the content of summary.json
function Run:summary()
  local desc = self.model:description()
  local info = self.model:info()
  return {
    format = "nanostage-summary/1",
    stage = self.name,
    template = self.template_name,
    versions = core.versions(),
    model_hash = model_hash(desc),
    units = "SI: m, rad, N, s; pad stiffness N/m",
    duration = info.duration,
    equilibrium = self:equilibrium_report(),
    rated_gaps = desc.rated_gaps,
    metrics = self:metrics(),
    slit = self:slit_metrics(),
    settling = self:settling(),
    servo = self:servo_report(),
    solver = self:stats(),
  }
end

-- run:slit_metrics([opts]) -> {signal = {PE0, MA, MSD}, window_s, speed}: the
-- settle-window statistics with the static value removed, and the moving
-- average and moving std over one exposure-slit time during scan_work (slit
-- 8 mm at the measured scan speed unless opts say otherwise; analysis.metrics)
function Run:slit_metrics(opts)
  local m = analysis.metrics(self, opts)
  local out = { window_s = m._info.window_s, speed = m._info.speed }
  for _, name in ipairs(m._info.signals) do out[name] = { PE0 = m[name].PE0, MA = m[name].MA, MSD = m[name].MSD } end
  return out
end

-- run:table_rows([cols[, signals]]) -> header, rows: the phase-metric table
-- as cells (the terminal's text, the GUI's table): header = {"signal", "SB
-- mean", ...}; rows = {{"e_x [nm]", "0.0000", ...}, ...} in nm / nrad, "-"
-- where a group has no samples; the motion errors, then (with a solver) the
-- measurement errors
function Run:table_rows(cols, signals)
  api.arg("run:table", 1, "cols", cols, "table", true)
  api.arg("run:table", 2, "signals", signals, "table", true)
  for i, c in ipairs(cols or {}) do
    if type(c) ~= "table" or type(c[1]) ~= "string" or type(c[2]) ~= "string" then
      error(("run:table: cols[%d] must be a pair {group, statistic} of strings"):format(i), 2)
    end
  end
  for i, n in ipairs(signals or {}) do
    if type(n) ~= "string" then error(("run:table: signals[%d] must be a signal name"):format(i), 2) end
  end
  cols = cols or { { "SB", "mean" }, { "Sca", "maxabs" }, { "Scw", "maxabs" }, { "St", "maxabs" },
                   { "PE", "mean" }, { "PE", "std" }, { "AL", "maxabs" } }
  local m = self:metrics()
  local header = { "signal" }
  for _, c in ipairs(cols) do
    header[#header + 1] = c[2] == "maxabs" and (c[1] .. " max|.|") or (c[1] .. " " .. c[2])
  end
  if not signals then
    signals = table.move(M.signals, 1, #M.signals, 1, {})
    for _, n in ipairs(self:measurement_errors()) do signals[#signals + 1] = n end
  end
  local rows = {}
  for _, sname in ipairs(signals) do
    local scale, unit = analysis.unit(sname)
    local row = { sname .. " [" .. unit .. "]" }
    for _, c in ipairs(cols) do
      local v = m[sname][c[1]][c[2]]
      row[#row + 1] = v and string.format("%.4f", v * scale) or "-"
    end
    rows[#rows + 1] = row
  end
  return header, rows
end

-- run:stats_line() -> "NAME: N samples, N steps, N RHS evaluations, T s
-- (INTEGRATOR)", the line under the table
function Run:stats_line()
  local st = self:stats()
  return ("%s: %d samples, %d steps, %d RHS evaluations, %.3f s (%s)"):format(
    self.name, st.samples, st.steps, st.rhs_evals + st.jac_rhs_evals, st.wall_s, st.integrator)
end

-- run:table([cols[, signals]]) -> the text table of run:table_rows
function Run:table(cols, signals)
  local header, rows = self:table_rows(cols, signals)
  local lines = {}
  for _, r in ipairs { header, table.unpack(rows) } do
    local out = { string.format("%-12s", r[1]) }
    for i = 2, #r do out[i] = string.format("%12s", r[i]) end
    lines[#lines + 1] = table.concat(out)
  end
  return table.concat(lines, "\n")
end

-- run:write(dir): timeseries.csv and summary.json as one result set
-- (nanostage.results: both written to temporaries, then renamed in, then
-- manifest.json naming the model hash); raises on I/O errors and Ctrl-C
function Run:write(dir)
  api.arg("run:write", 1, "dir", dir, "string")
  if self.streamed then
    error(("run:write: a streamed run wrote its result set to '%s' as it ran"):format(api.excerpt(self.streamed)), 2)
  end
  local header = csv_header(self.core:columns())
  local summary = self:summary()
  return require("nanostage.results").write(dir, {
    { "timeseries.csv", function(temp) return self.core:write_csv(temp, header) end },
    { "summary.json", json.encode(summary, true) .. "\n" },
  }, { run = summary.model_hash, stage = self.name })
end

api.methods(Run, "run")
M.Run = Run
return M
