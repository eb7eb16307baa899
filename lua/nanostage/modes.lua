-- Linear analysis of a stage (docs/MODEL.md §7, docs/LINEAR_ANALYSIS.md): its
-- modes and frequency responses at the static equilibrium, the mode table,
-- modes.csv / modes.json / frf_*.csv / bode_*.svg and .png, and `nanostage modes`.
local core = require "nanostage.core"
local json = require "nanostage.json"
local api = require "nanostage.api"

local M = {}

-- the kinds of the arguments (api.arg)
local STAGE = api.is("a stage or a stage name", function(v)
  return type(v) == "string" or getmetatable(v) == require("nanostage.stage").Stage
end)
local MODE = api.record("a mode of model:modes() (a table with participation)", { participation = "table" })
local MODES = api.list_of("a list of modes (model:modes())", MODE)
local INFO = api.record("the info of model:modes() (a table with dofs)", { dofs = "table" })
local FRF = api.record("a frequency response of model:frf() (a table with freqs, outputs and units)",
  { freqs = "table", outputs = "table", units = "table" })
local RESULT = api.record("a result of modes.analyze (a table with modes, info and frf)",
  { modes = "table", info = "table", frf = "table" })

M.dofs = { "x", "y", "z", "thx", "thy", "thz" }

-- n frequencies from f1 to f2 (Hz), evenly spaced in log
function M.logspace(f1, f2, n)
  api.arg("modes.logspace", 1, "f1", f1, "number")
  api.arg("modes.logspace", 2, "f2", f2, "number")
  api.arg("modes.logspace", 3, "n", n, "number")
  local out = {}
  for i = 0, n - 1 do out[i + 1] = f1 * (f2 / f1) ^ (i / (n - 1)) end
  return out
end

-- "stage 'X' (template FILE)" for messages
local function where(stage)
  local file = stage.template and stage.template.file
  return ("stage '%s' (template %s)"):format(stage.name, file or stage.template_name or "?")
end

-- the names of a model's actuators, in element order
local function actuators(model)
  local out = {}
  for _, e in ipairs(model:description().elements or {}) do
    if e.kind == "actuator" then out[#out + 1] = e.name end
  end
  return out
end

-- analyze(stage | name, opts) -> result {stage, template, modes, info, frf}:
-- opts.frf = list of actuator names (default every actuator; false: none),
-- opts.freqs = frequencies in Hz (default 200 from 1 Hz to 5 kHz),
-- opts.rigid_tol. Raises one message naming the stage and its template file
-- when the template fails to build, the equilibrium fails or an actuator is unknown.
function M.analyze(stage, opts)
  api.arg("modes.analyze", 1, "stage", stage, STAGE)
  opts = api.arg("modes.analyze", 2, "opts", opts, "table", true) or {}
  if type(stage) == "string" then stage = require("nanostage").stage(stage) end
  local ok, model = pcall(stage.compile, stage)
  if not ok then error(("%s: %s"):format(where(stage), tostring(model)), 0) end
  local ok2, modes, info = pcall(model.modes, model, { rigid_tol = opts.rigid_tol })
  if not ok2 then error(("%s: %s"):format(where(stage), tostring(modes)), 0) end
  local result = { stage = stage.name, template = stage.template_name, template_file = stage.template.file,
                   modes = modes, info = info, frf = {} }
  if opts.frf ~= false then
    local freqs = opts.freqs or M.logspace(1, 5000, 200)
    for _, a in ipairs(opts.frf or actuators(model)) do
      local ok3, r = pcall(model.frf, model, a, freqs)
      if not ok3 then error(("%s: %s"):format(where(stage), tostring(r)), 0) end
      result.frf[#result.frf + 1] = r
    end
  end
  return result
end

-- the largest kinetic-energy shares of a mode: "beam thz 93%, carrier y 5%"
function M.participation_text(mode, n, min)
  api.arg("modes.participation_text", 1, "mode", mode, MODE)
  api.arg("modes.participation_text", 2, "n", n, "number", true)
  api.arg("modes.participation_text", 3, "min", min, "number", true)
  local list = {}
  for body, p in pairs(mode.participation) do
    for _, k in ipairs(M.dofs) do
      if p[k] > (min or 0.02) then list[#list + 1] = { body .. " " .. k, p[k] } end
    end
  end
  table.sort(list, function(a, b) return a[2] > b[2] end)
  local parts = {}
  for i = 1, math.min(n or 3, #list) do parts[i] = ("%s %.0f%%"):format(list[i][1], 100 * list[i][2]) end
  return table.concat(parts, ", ")
end

-- the mode table as text: number, kind, frequency, damping, participation
function M.table(modes, nmax)
  api.arg("modes.table", 1, "modes", modes, MODES)
  api.arg("modes.table", 2, "nmax", nmax, "number", true)
  local lines = { ("%3s  %-7s  %12s  %12s  %9s  %s"):format("#", "kind", "f [Hz]", "f0 [Hz]", "zeta [%]",
                                                            "kinetic energy (largest shares)") }
  for i, m in ipairs(modes) do
    if nmax and i > nmax then break end
    if m.kind == "rigid" then
      lines[#lines + 1] = ("%3d  %-7s  %12s  %12s  %9s  %s: %s"):format(i, "rigid", "0", "0", "-",
        m.axis and (m.axis .. " axis (no stiffness open loop)") or "free", M.participation_text(m))
    else
      lines[#lines + 1] = ("%3d  %-7s  %12.3f  %12.3f  %9.3f  %s"):format(i, m.overdamped and "overdmp" or "elastic",
        m.frequency_hz, m.undamped_hz, 100 * m.damping_ratio, M.participation_text(m))
    end
  end
  return table.concat(lines, "\n")
end

local function num(v) return v == nil and "" or ("%.10g"):format(v) end

-- modes.csv: one row per mode; shape and kinetic-energy fraction of every
-- body coordinate (SI: shapes in m and rad, normalized to a largest component 1)
function M.csv(modes, info)
  api.arg("modes.csv", 1, "modes", modes, MODES)
  api.arg("modes.csv", 2, "info", info, INFO)
  local head = { "mode", "kind", "frequency_hz", "natural_hz", "undamped_hz", "damping_ratio", "axis", "label" }
  for _, d in ipairs(info.dofs) do head[#head + 1] = "shape_" .. d end
  for _, d in ipairs(info.dofs) do head[#head + 1] = "energy_" .. d end
  local rows = { table.concat(head, ",") }
  for i, m in ipairs(modes) do
    local r = { i, m.kind, num(m.frequency_hz), num(m.natural_hz), num(m.undamped_hz), num(m.damping_ratio),
                m.axis or "", '"' .. m.label .. '"' }
    for _, d in ipairs(info.dofs) do
      local b, k = d:match "^(.*)%.([^.]+)$"
      r[#r + 1] = num(m.shape[b][k])
    end
    for _, d in ipairs(info.dofs) do
      local b, k = d:match "^(.*)%.([^.]+)$"
      r[#r + 1] = num(m.participation[b][k])
    end
    rows[#rows + 1] = table.concat(r, ",")
  end
  return table.concat(rows, "\n") .. "\n"
end

-- frf_<actuator>.csv: frequency and, per output, re, im, magnitude, phase
function M.frf_csv(r)
  api.arg("modes.frf_csv", 1, "r", r, FRF)
  local head = { "f [Hz]" }
  for i, o in ipairs(r.outputs) do
    local u = r.units[i]
    for _, q in ipairs { "re", "im", "mag" } do head[#head + 1] = ("%s_%s [%s]"):format(o, q, u) end
    head[#head + 1] = o .. "_phase [deg]"
  end
  local rows = { table.concat(head, ",") }
  for k, f in ipairs(r.freqs) do
    local row = { num(f) }
    for _, o in ipairs(r.outputs) do
      local h = r[o]
      row[#row + 1] = num(h.re[k]); row[#row + 1] = num(h.im[k])
      row[#row + 1] = num(h.magnitude[k]); row[#row + 1] = num(h.phase[k])
    end
    rows[#rows + 1] = table.concat(row, ",")
  end
  return table.concat(rows, "\n") .. "\n"
end

-- a Bode plot (magnitude and phase over log frequency) of the chosen outputs
-- as a standalone SVG (the PNG beside it: nanostage.plot.bode)
function M.bode_svg(r, outputs, title)
  api.arg("modes.bode_svg", 1, "r", r, FRF)
  api.arg("modes.bode_svg", 2, "outputs", outputs, "table", true)
  api.arg("modes.bode_svg", 3, "title", title, "string", true)
  outputs = outputs or r.outputs
  local W, H, L, R, T, gap = 760, 560, 80, 150, 40, 40
  local ph = (H - T - 2 * gap - 20) / 2
  local f1, f2 = r.freqs[1], r.freqs[#r.freqs]
  if f1 <= 0 then f1 = r.freqs[2] end
  local lmin, lmax = math.huge, -math.huge
  for _, o in ipairs(outputs) do
    for _, v in ipairs(r[o].magnitude) do
      if v > 0 then lmin, lmax = math.min(lmin, math.log(v, 10)), math.max(lmax, math.log(v, 10)) end
    end
  end
  if lmin == math.huge then lmin, lmax = -12, -6 end
  lmin, lmax = math.floor(lmin), math.ceil(lmax)
  if lmax - lmin > 10 then lmin = lmax - 10 end
  if lmax == lmin then lmax = lmin + 1 end
  local function X(f) return L + (W - L - R) * (math.log(f, 10) - math.log(f1, 10)) / (math.log(f2, 10) - math.log(f1, 10)) end
  local function Y1(v) return T + ph * (1 - (math.log(math.max(v, 1e-300), 10) - lmin) / (lmax - lmin)) end
  local function Y2(p) return T + ph + gap + ph * (1 - (p + 180) / 360) end
  local colours = { "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b" }
  local s = { ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">'):format(W, H),
              ('<rect width="%d" height="%d" fill="white"/>'):format(W, H),
              ('<text x="%d" y="22" font-size="14">%s</text>'):format(L, title or ("Frequency response: " .. r.actuator)) }
  -- frames, decades and labels
  for _, y0 in ipairs { T, T + ph + gap } do
    s[#s + 1] = ('<rect x="%d" y="%.1f" width="%d" height="%.1f" fill="none" stroke="black"/>'):format(L, y0, W - L - R, ph)
  end
  for e = math.ceil(math.log(f1, 10) - 1e-9), math.floor(math.log(f2, 10) + 1e-9) do
    local x = X(10 ^ e)
    s[#s + 1] = ('<line x1="%.1f" y1="%d" x2="%.1f" y2="%.1f" stroke="#ddd"/>'):format(x, T, x, T + 2 * ph + gap)
    s[#s + 1] = ('<text x="%.1f" y="%.1f" text-anchor="middle">%g</text>'):format(x, T + 2 * ph + gap + 16, 10 ^ e)
  end
  for e = lmin, lmax do
    local y = Y1(10 ^ e)
    s[#s + 1] = ('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>'):format(L, y, W - R, y)
    s[#s + 1] = ('<text x="%d" y="%.1f" text-anchor="end">1e%d</text>'):format(L - 4, y + 4, e)
  end
  for _, p in ipairs { -180, -90, 0, 90, 180 } do
    local y = Y2(p)
    s[#s + 1] = ('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>'):format(L, y, W - R, y)
    s[#s + 1] = ('<text x="%d" y="%.1f" text-anchor="end">%d</text>'):format(L - 4, y + 4, p)
  end
  s[#s + 1] = ('<text x="%d" y="%.1f" text-anchor="middle">f [Hz]</text>'):format((L + W - R) // 2, H - 6.0)
  s[#s + 1] = ('<text x="16" y="%.1f" transform="rotate(-90 16 %.1f)" text-anchor="middle">|H| [m/N, rad/N]</text>'):format(T + ph / 2, T + ph / 2)
  s[#s + 1] = ('<text x="16" y="%.1f" transform="rotate(-90 16 %.1f)" text-anchor="middle">phase [deg]</text>'):format(T + 1.5 * ph + gap, T + 1.5 * ph + gap)
  -- curves and legend
  for i, o in ipairs(outputs) do
    local c = colours[(i - 1) % #colours + 1]
    local pm, pp = {}, {}
    for k, f in ipairs(r.freqs) do
      if f > 0 then
        pm[#pm + 1] = ("%.1f,%.1f"):format(X(f), math.min(math.max(Y1(r[o].magnitude[k]), T), T + ph))
        pp[#pp + 1] = ("%.1f,%.1f"):format(X(f), Y2(r[o].phase[k]))
      end
    end
    s[#s + 1] = ('<polyline fill="none" stroke="%s" stroke-width="1.5" points="%s"/>'):format(c, table.concat(pm, " "))
    s[#s + 1] = ('<polyline fill="none" stroke="%s" stroke-width="1" points="%s"/>'):format(c, table.concat(pp, " "))
    s[#s + 1] = ('<text x="%d" y="%d" fill="%s">%s [%s]</text>'):format(W - R + 10, T + 16 * i, c, o, r.units[i] or "")
  end
  s[#s + 1] = "</svg>"
  return table.concat(s, "\n") .. "\n"
end

-- the content of modes.json
function M.summary(result)
  api.arg("modes.summary", 1, "result", result, RESULT)
  local modes = {}
  for i, m in ipairs(result.modes) do
    modes[i] = { index = i, kind = m.kind, frequency_hz = m.frequency_hz, natural_hz = m.natural_hz,
                 undamped_hz = m.undamped_hz, damping_ratio = m.damping_ratio, overdamped = m.overdamped,
                 axis = m.axis, label = m.label, body = m.body, dof = m.dof, mac = m.mac,
                 shape = m.shape, participation = m.participation }
  end
  local eig = {}
  for i, e in ipairs(result.info.eigenvalues) do eig[i] = { re = e[1], im = e[2] } end
  return { format = "nanostage-modes/1", stage = result.stage, template = result.template,
           units = "SI; frequencies Hz; shapes m and rad (largest component 1); participation: kinetic-energy fractions",
           versions = core.versions(), nrigid = result.info.nrigid, k_asymmetry = result.info.asymmetry,
           modes = modes, eigenvalues_rad_per_s = eig }
end

local function write(path, text)
  local ok, err = core.fs_write_atomic(path, text)
  if not ok then error(err, 0) end
end

-- write(dir, result): modes.csv, modes.json, and per actuator frf_<name>.csv
-- and bode_<name>.svg and .png, each written atomically; returns the file names
function M.write(dir, result)
  api.arg("modes.write", 1, "dir", dir, "string")
  api.arg("modes.write", 2, "result", result, RESULT)
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  local files = { "modes.csv", "modes.json" }
  write(dir .. "/modes.csv", M.csv(result.modes, result.info))
  write(dir .. "/modes.json", json.encode(M.summary(result), true) .. "\n")
  for _, r in ipairs(result.frf) do
    write(dir .. "/frf_" .. r.actuator .. ".csv", M.frf_csv(r))
    local title = ("%s: %s to the operating point's motion"):format(result.stage, r.actuator)
    write(dir .. "/bode_" .. r.actuator .. ".svg", M.bode_svg(r, nil, title))
    require("nanostage.plot").bode(r, dir .. "/bode_" .. r.actuator .. ".png", { title = title })
    files[#files + 1] = "frf_" .. r.actuator .. ".csv"
    files[#files + 1] = "bode_" .. r.actuator .. ".svg"
    files[#files + 1] = "bode_" .. r.actuator .. ".png"
  end
  return files
end

-- command(stage, opt) -> 0, for `nanostage modes STAGE` (lua/nanostage/cli.lua
-- parses the options: output, n, fmin, fmax, no-frf); raises on bad input
function M.command(stage, opt)
  api.arg("modes.command", 1, "stage", stage, "string")
  api.arg("modes.command", 2, "opt", opt, "table")
  local fmin, fmax = tonumber(opt.fmin or 1), tonumber(opt.fmax or 5000)
  if not fmin or not fmax or fmin <= 0 or fmax <= fmin then
    error(("modes: --fmin and --fmax must be frequencies 0 < fmin < fmax (Hz), got %s and %s")
      :format(opt.fmin or 1, opt.fmax or 5000), 0)
  end
  local n = opt.n and tonumber(opt.n)
  if opt.n and not (n and n >= 1 and n % 1 == 0) then
    error(("modes: -n expects a whole number of modes >= 1, got '%s'"):format(opt.n), 0)
  end
  local aopts = { freqs = M.logspace(fmin, fmax, 200) }
  if opt["no-frf"] then aopts.frf = false end
  local result = M.analyze(stage, aopts)
  local dir = opt.output or ("out/" .. stage .. "-modes")
  local files = M.write(dir, result)
  io.stdout:write(("%s: %d modes (%d rigid) at the static equilibrium, open loop\n"):format(stage, #result.modes,
                                                                                            result.info.nrigid))
  io.stdout:write(M.table(result.modes, n), "\n")
  io.stdout:write(("wrote %s/{%s}\n"):format(dir, table.concat(files, ",")))
  return 0
end

return M
