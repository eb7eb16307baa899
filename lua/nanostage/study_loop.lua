-- The servo's loops on a stage's linear model (docs/SERVO.md §4.1): the plant
-- of each controlled axis from the open-loop frequency responses
-- (docs/LINEAR_ANALYSIS.md), its lowest resonance, the crossover rule that
-- gives a servo its bandwidths and notches from those resonances, and the
-- SISO loop margins of a servo on it. The studies use it to give each stage
-- instance a servo tuned to its own modes (library/servos/servo_paper.yaml).
--   local loop = require "nanostage.study_loop"
--   local rule = loop.rule "htype_paper"          -- {x = {f1, bandwidth, notch}, ...}
--   local m = loop.margins("htype_paper", "servo_paper")  -- {x = {pm_deg, gm_db, ...}, ...}
-- The loops are taken one axis at a time (the others open), from the motion
-- errors of the operating point (the true pose; the interferometers read the
-- same point in the H-type's layout), base as the stage has it.
local ns = require "nanostage"
local api = require "nanostage.api"

local M = {}

-- the kinds of the arguments (api.arg)
local STAGE = api.is("a stage or a stage name", function(v)
  return type(v) == "string" or getmetatable(v) == require("nanostage.stage").Stage
end)
local function positive(v) return type(v) == "number" and v > 0 and v < math.huge end
local FREQS = api.is("a list of frequencies in Hz (numbers > 0)", function(v)
  if type(v) ~= "table" or #v < 1 then return false end
  for i = 1, #v do if not positive(v[i]) then return false end end
  return true
end)
local COMPLEX = api.list_of("a list of complex numbers {re, im}", api.is("{re, im}", function(c)
  return type(c) == "table" and type(c[1]) == "number" and type(c[2]) == "number"
end))
local POSITIVE = api.is("a finite number > 0", positive)
local NOTCH = api.record("a notch {frequency, zeta_z, zeta_p}", { frequency = "number", zeta_z = "number", zeta_p = "number" })
local AXIS = api.is("a compiled servo axis (model:servo().axes[a]: kp, ki, kd, tau, notches)", function(v)
  if type(v) ~= "table" then return false end
  for _, k in ipairs { "kp", "ki", "kd", "tau" } do
    if type(v[k]) ~= "number" then return false end
  end
  if v.notches ~= nil and not api.list_of("notches", NOTCH).test(v.notches) then return false end
  return true
end)
local MOUNTS = { clamped = true, isolated = true }
local function mount_of(fname, opts, allowed)
  opts = api.options(fname, opts, allowed)
  if opts.mount ~= nil and not MOUNTS[opts.mount] then
    error(("%s: option 'mount' must be \"clamped\" or \"isolated\", got %s"):format(fname, api.excerpt(opts.mount)), 3)
  end
  return opts
end

M.AXES = { "x", "y", "thz" }
M.FMIN = 30 -- Hz: resonances below (isolators 1.5 Hz, the AB_bb_h carrier's 12.2 Hz flexure yaw) lie inside the loops' bandwidth
M.PEAK = 2 -- a resonance lifts the plant at least this factor (6 dB) above its rigid-body line
M.RATIO = 4 -- crossover = f1 / RATIO, rounded down to M.STEP
M.STEP = 5 -- Hz
M.NOTCH = { zeta_z = 0.01, zeta_p = 0.3 }
M.PM_MIN, M.GM_MIN = 30, 6 -- degrees, dB: the acceptance of a servo

-- frequencies f1..f2 Hz, n points, logarithmic
local function logspace(f1, f2, n)
  local out = {}
  for i = 0, n - 1 do out[i + 1] = f1 * (f2 / f1) ^ (i / (n - 1)) end
  return out
end

local function mul(a, b) return { a[1] * b[1] - a[2] * b[2], a[1] * b[2] + a[2] * b[1] } end
local function div(a, b)
  local d = b[1] * b[1] + b[2] * b[2]
  return { (a[1] * b[1] + a[2] * b[2]) / d, (a[2] * b[1] - a[1] * b[2]) / d }
end
local function abs(a) return math.sqrt(a[1] * a[1] + a[2] * a[2]) end

local function stage_of(s)
  if type(s) == "string" then return ns.stage(s) end
  return s
end

-- loop.plants(stage[, freqs]) -> {freqs, x = {{re, im}, ...}, y = ..., thz = ...}:
-- the open-loop response of each axis's command (as the servo shares it:
-- the x force split equally between the two x motors at the nominal
-- position, the yaw moment as ±M/(y2 − y1) on the motors at y1 < y2, the y
-- force on the y motor) to that axis's motion error, m/N and rad/(N·m).
-- stage: a library name or a stage object (its servo, if any, is ignored:
-- the plant is open loop). Raises when the stage is not an H-type with two
-- x motors and a y motor.
function M.plants(stage, freqs)
  api.arg("study_loop.plants", 1, "stage", stage, STAGE)
  api.arg("study_loop.plants", 2, "freqs", freqs, FREQS, true)
  local s = stage_of(stage):copy()
  s.params.servo, s.params.servo_options = nil, nil -- (the plant is open loop)
  local model = s:compile()
  freqs = freqs or logspace(1, 2000, 2400)
  local d = model:description()
  local pos = {}
  for _, mk in ipairs(d.markers) do pos[mk.name] = mk.p end
  local xs = {}
  for _, e in ipairs(d.elements) do
    if e.kind == "actuator" and e.axis == "x" then xs[#xs + 1] = e.name end
  end
  if #xs ~= 2 or not pos.motor_y then
    error(("study_loop.plants: stage '%s' needs two x motors and a y motor (has %d x motors)"):format(s.name, #xs), 0)
  end
  table.sort(xs, function(a, b) return pos[a][2] < pos[b][2] end)
  local h1, h2, hy = model:frf(xs[1], freqs), model:frf(xs[2], freqs), model:frf("motor_y", freqs)
  local arm = pos[xs[2]][2] - pos[xs[1]][2]
  local out = { freqs = freqs, x = {}, y = {}, thz = {}, arm = arm }
  for i = 1, #freqs do
    out.x[i] = { 0.5 * (h1.e_x.re[i] + h2.e_x.re[i]), 0.5 * (h1.e_x.im[i] + h2.e_x.im[i]) }
    out.y[i] = { hy.e_y.re[i], hy.e_y.im[i] }
    out.thz[i] = { (h1.e_thz.re[i] - h2.e_thz.re[i]) / arm, (h1.e_thz.im[i] - h2.e_thz.im[i]) / arm }
  end
  return out
end

-- loop.resonances(plant, freqs, rigid) -> {{f, lift}, ...}: the local maxima
-- of |P(f)|·(2πf)²·rigid (the plant over its rigid-body line 1/(rigid ω²),
-- rigid the axis's mass or inertia) above M.FMIN that reach M.PEAK, by frequency
function M.resonances(plant, freqs, rigid)
  api.arg("study_loop.resonances", 1, "plant", plant, COMPLEX)
  api.arg("study_loop.resonances", 2, "freqs", freqs, FREQS)
  api.arg("study_loop.resonances", 3, "rigid", rigid, POSITIVE)
  if #plant ~= #freqs then
    error(("study_loop.resonances: %d plant values for %d frequencies"):format(#plant, #freqs), 2)
  end
  local g, out = {}, {}
  for i, f in ipairs(freqs) do g[i] = abs(plant[i]) * (2 * math.pi * f) ^ 2 * rigid end
  for i = 2, #freqs - 1 do
    if freqs[i] > M.FMIN and g[i] >= M.PEAK and g[i] > g[i - 1] and g[i] >= g[i + 1] then
      out[#out + 1] = { f = freqs[i], lift = g[i] }
    end
  end
  return out
end

-- the rigid-body mass (inertia) of each axis as the servo's gain rule uses it
local function rigid_of(stage)
  local s = stage_of(stage):copy()
  s:set("servo", "servo_150hz")
  local sv = s:compile():servo()
  local out = {}
  for _, a in ipairs(M.AXES) do out[a] = sv.axes[a] and sv.axes[a].plant end
  return out
end

-- loop.rule(stage[, opts]) -> {x = {f1, lift, bandwidth, notch = {frequency, zeta_z,
-- zeta_p}}, y = ..., thz = ...}: the crossover rule of docs/SERVO.md §4.1 on
-- the stage's plants: f1 the lowest resonance (M.resonances), crossover f1 /
-- M.RATIO rounded down to M.STEP Hz, a notch at f1 (rounded to 1 Hz). An axis
-- without a resonance below 2 kHz gets f1 = nil, bandwidth = nil (the rule
-- does not bound it) and no notch. opts.mount: "clamped" or "isolated" (default the stage's).
function M.rule(stage, opts)
  api.arg("study_loop.rule", 1, "stage", stage, STAGE)
  opts = mount_of("study_loop.rule", opts, { "mount" })
  local s = stage_of(stage):copy()
  if opts.mount then s:set("base.mount", opts.mount) end
  local p, rigid = M.plants(s), rigid_of(s)
  local out = {}
  for _, a in ipairs(M.AXES) do
    local f1 = rigid[a] and M.resonances(p[a], p.freqs, rigid[a])[1]
    if f1 then
      out[a] = { f1 = f1.f, lift = f1.lift, bandwidth = math.floor(f1.f / M.RATIO / M.STEP) * M.STEP,
                 notch = { frequency = math.floor(f1.f + 0.5), zeta_z = M.NOTCH.zeta_z, zeta_p = M.NOTCH.zeta_p } }
    else
      out[a] = {}
    end
  end
  return out
end

-- C(jω) of one compiled servo axis (model:servo().axes[a]): the parallel PID
-- with its filtered derivative, times its notches
function M.controller(ax, w)
  api.arg("study_loop.controller", 1, "ax", ax, AXIS)
  api.arg("study_loop.controller", 2, "w", w, POSITIVE)
  local s = { 0, w }
  local c = { ax.kp, -ax.ki / w }
  local dterm = div(s, { 1, ax.tau * w })
  c = { c[1] + ax.kd * dterm[1], c[2] + ax.kd * dterm[2] }
  for _, n in ipairs(ax.notches or {}) do
    local wn = 2 * math.pi * n.frequency
    c = mul(c, div({ wn * wn - w * w, 2 * n.zeta_z * wn * w }, { wn * wn - w * w, 2 * n.zeta_p * wn * w }))
  end
  return c
end

-- loop.margins(stage, servo[, opts]) -> {x = {bandwidth, crossover_hz, pm_deg,
-- gm_db, gm_hz, ok}, ...}: the SISO loop L = C·P of each controlled axis on
-- the stage (opts.mount: "clamped" or "isolated", default the stage's own;
-- opts.options: servo_options). crossover_hz: the lowest frequency where |L|
-- falls through 1; pm_deg: the smallest phase margin over every such fall
-- (at pm_hz: a resonance that lifts |L| above 1 again counts); gm_db: the
-- smallest gain margin over the −180° crossings above the crossover, at
-- gm_hz (math.huge when there is none); ok: pm_deg >= M.PM_MIN and gm_db >= M.GM_MIN.
function M.margins(stage, servo, opts)
  api.arg("study_loop.margins", 1, "stage", stage, STAGE)
  api.arg("study_loop.margins", 2, "servo", servo, "string")
  opts = mount_of("study_loop.margins", opts, { "mount", "options" })
  local s = stage_of(stage):copy()
  if opts.mount then s:set("base.mount", opts.mount) end
  s:set("servo", servo)
  if opts.options then s:set("servo_options", opts.options) end
  local sv = s:compile():servo()
  local p = M.plants(s)
  local out = {}
  for _, a in ipairs(M.AXES) do
    local ax = sv.axes[a]
    if ax then
      local L, falls = {}, {}
      for i, f in ipairs(p.freqs) do
        L[i] = mul(M.controller(ax, 2 * math.pi * f), p[a][i])
        if i > 1 and abs(L[i - 1]) >= 1 and abs(L[i]) < 1 then falls[#falls + 1] = i end
      end
      local r = { bandwidth = ax.bandwidth, gm_db = math.huge }
      for _, i in ipairs(falls) do
        local pm = 180 + math.deg(math.atan(L[i][2], L[i][1]))
        if pm > 180 then pm = pm - 360 end
        if not r.pm_deg or pm < r.pm_deg then r.pm_deg, r.pm_hz = pm, p.freqs[i] end
      end
      if falls[1] then
        r.crossover_hz = p.freqs[falls[1]]
        for i = falls[1] + 1, #p.freqs do
          if L[i - 1][2] * L[i][2] <= 0 and L[i][1] < 0 then
            local gm = -20 * math.log(abs(L[i]), 10)
            if gm < r.gm_db then r.gm_db, r.gm_hz = gm, p.freqs[i] end
          end
        end
      end
      r.ok = r.pm_deg ~= nil and r.pm_deg >= M.PM_MIN and r.gm_db >= M.GM_MIN
      out[a] = r
    end
  end
  return out
end

return M
