-- A simulated run: equilibrium, transient, metrics, and the run directory
-- (timeseries.csv, summary.json) written atomically.
local core = require "nanostage.core"
local json = require "nanostage.json"

local M = {}
local Run = {}
Run.__index = Run

-- the motion errors every model has; a run's signals() adds its sensors'
-- columns: readings (channel names), measured DOFs m_*, measurement errors e_m*
M.signals = { "e_x", "e_y", "e_z", "e_thx", "e_thy", "e_thz" }
M.groups = { "Sca", "Scw", "St", "PE", "SB", "SS", "AL" }

-- unit of a column in files, and its display scale/unit in tables
local function file_unit(c)
  if c == "t" then return "s" elseif c == "phase" then return nil
  elseif c:match "^F_" then return "N" elseif c:match "^e_m?th" or c:match "^m_th" then return "rad" end
  return "m"
end
local function display(c)
  if c:match "^e_m?th" or c:match "^m_th" then return 1e9, "nrad" end
  return 1e9, "nm"
end
M.display = display

-- simulate(stage, opts) -> run; opts: trajectory (library name), integrator,
-- tol_scale (multiplies every tolerance), sample_rate (Hz). Raises a Lua
-- error with the kernel's message when the equilibrium or the run fails.
function M.simulate(stage, opts)
  local s = stage
  if opts.trajectory or opts.integrator or opts.tol_scale or opts.sample_rate then
    s = stage:copy()
    if opts.trajectory then s:set("trajectory", opts.trajectory) end
    if opts.integrator then s:set("solver.integrator", opts.integrator) end
    if opts.sample_rate then s:set("solver.sample_rate", opts.sample_rate) end
    if opts.tol_scale then
      for _, k in ipairs { "rtol", "atol_pos", "atol_ang", "atol_vel", "atol_omega" } do
        s:set("solver." .. k, s:get("solver." .. k) * opts.tol_scale)
      end
    end
  end
  local run = M.from_model(s:compile(), s.name, s.template_name)
  run.stage = s
  return run
end

-- from_model(model, name, template) -> run of a compiled model (e.g. loaded
-- from a dump): equilibrium, then the transient
function M.from_model(model, name, template_name)
  local eq, err = model:equilibrium()
  if not eq then error(("stage '%s': %s"):format(name, err), 0) end
  local r = model:simulate(eq.x)
  local ok, msg = r:ok()
  if not ok then error(("stage '%s': %s"):format(name, msg), 0) end
  return setmetatable({ name = name, template_name = template_name, model = model, eq = eq, core = r }, Run)
end

-- run:signals() -> the motion errors, then the sensor columns of the run (the
-- channels' readings, the measured DOFs m_* and the measurement errors e_m*)
function Run:signals()
  if not self._signals then
    local sig, fixed = {}, { t = true, phase = true, x = true, y = true }
    for _, n in ipairs(M.signals) do sig[#sig + 1], fixed[n] = n, true end
    for _, c in ipairs(self.core:columns()) do
      if not fixed[c] and not c:match "^F_" then sig[#sig + 1] = c end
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

-- the equilibrium report for files: gaps in m, forces in N, stiffness in N/m
function Run:equilibrium_report()
  local pads = {}
  for _, e in ipairs(self.eq.elements) do
    if e.kind == "pad" then pads[#pads + 1] = { name = e.name, gap = e.gap, force = e.force, stiffness = e.stiffness } end
  end
  local sb = {}
  for i, n in ipairs(M.signals) do sb[n] = self.eq.errors[i] end
  for _, n in ipairs(self:signals()) do
    if self.eq.values and self.eq.values[n] ~= nil then sb[n] = self.eq.values[n] end
  end
  return { residual = self.eq.residual, iterations = self.eq.iterations, hold_x = self.eq.hold_x,
           hold_y = self.eq.hold_y, pads = pads, sb = sb }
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
    model_hash = core.hash(json.encode(desc)),
    units = "SI: m, rad, N, s; pad stiffness N/m",
    duration = info.duration,
    equilibrium = self:equilibrium_report(),
    rated_gaps = desc.rated_gaps,
    metrics = self:metrics(),
    solver = self:stats(),
  }
end

-- run:table([cols[, signals]]) -> a text table of the phase metrics in nm /
-- nrad: the motion errors, then (with a solver) the measurement errors
function Run:table(cols, signals)
  cols = cols or { { "SB", "mean" }, { "Sca", "maxabs" }, { "Scw", "maxabs" }, { "St", "maxabs" },
                   { "PE", "mean" }, { "PE", "std" }, { "AL", "maxabs" } }
  local m = self:metrics()
  local out = { string.format("%-12s", "signal") }
  for _, c in ipairs(cols) do
    local label = c[2] == "maxabs" and (c[1] .. " max|.|") or (c[1] .. " " .. c[2])
    out[#out + 1] = string.format("%12s", label)
  end
  local lines = { table.concat(out) }
  if not signals then
    signals = table.move(M.signals, 1, #M.signals, 1, {})
    for _, n in ipairs(self:measurement_errors()) do signals[#signals + 1] = n end
  end
  for _, sname in ipairs(signals) do
    local scale, unit = display(sname)
    local row = { string.format("%-12s", sname .. " [" .. unit .. "]") }
    for _, c in ipairs(cols) do
      local v = m[sname][c[1]][c[2]]
      row[#row + 1] = v and string.format("%12.4f", v * scale) or string.format("%12s", "-")
    end
    lines[#lines + 1] = table.concat(row)
  end
  return table.concat(lines, "\n")
end

-- run:write(dir): timeseries.csv and summary.json, each written to a
-- temporary name, fsynced and renamed; raises on I/O errors
function Run:write(dir)
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  local cols = self.core:columns()
  local header = {}
  for i, c in ipairs(cols) do
    local u = file_unit(c)
    header[i] = u and (c .. " [" .. u .. "]") or c
  end
  ok, err = self.core:write_csv(dir .. "/timeseries.csv", header)
  if not ok then error(err, 0) end
  ok, err = core.fs_write_atomic(dir .. "/summary.json", json.encode(self:summary(), true) .. "\n")
  if not ok then error(err, 0) end
  return dir
end

M.Run = Run
return M
