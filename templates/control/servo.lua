-- Servo controller (docs/MODEL.md §4.5, docs/SERVO.md): a PID with a filtered
-- derivative per controlled axis (x, y, θz), gains from a bandwidth and phase
-- margin (the kernel's rule) or given; the library kind `servo`, and the
-- description the topology templates put into `servo`.

-- one axis: whether it is controlled, and overrides of the servo's rule or
-- explicit gains
local function axis(doc, unit)
  return { "table", default = {}, doc = doc, fields = {
    control = { "enum", values = { "auto", "on", "off" }, default = "auto",
                doc = "auto: controlled when the stage has the motors for it; on: required (an error without them)" },
    bandwidth = { "frequency", optional = true, range = { 0 }, open = true, doc = "this axis's crossover frequency" },
    kp = { "number", optional = true, doc = "explicit proportional gain, N/" .. unit .. " (replaces the rule)" },
    ki = { "number", optional = true, doc = "explicit integral gain, N/(" .. unit .. ".s)" },
    kd = { "number", optional = true, doc = "explicit derivative gain, N.s/" .. unit },
    tau = { "time", optional = true, range = { 0 }, doc = "derivative filter time constant (explicit gains)" },
    notches = { "list", optional = true, doc = "notch filters in series with the PID (at most 2), against "
                .. "lightly damped structural modes inside the loop", of = { "table", fields = {
      frequency = { "frequency", required = true, range = { 0 }, open = true, doc = "notch frequency" },
      zeta_z = { "dimensionless", default = 0.02, range = { 0 }, doc = "damping of the zeros (depth ζ_z/ζ_p)" },
      zeta_p = { "dimensionless", default = 0.3, range = { 0 }, open = true, doc = "damping of the poles (width)" },
    } } },
  } }
end

local params = {
  mode = { "enum", values = { "continuous", "sampled" }, default = "continuous",
           doc = "controller states in the ODE, or a discrete controller with zero-order hold at `rate`" },
  rate = { "frequency", default = "10 kHz", range = { 0 }, open = true,
           doc = "servo rate of the sampled controller (at most the sample rate)" },
  measured = { "enum", values = { "interferometers", "true_pose" }, default = "interferometers",
               doc = "feedback from the displacement solver's result, or the true operating-point pose" },
  bandwidth = { "frequency", default = "100 Hz", range = { 0 }, open = true, doc = "crossover frequency of every axis" },
  phase_margin = { "angle", default = "45 deg", range = { 0 }, open = true, doc = "phase margin at the crossover" },
  integrator_ratio = { "dimensionless", default = 10, range = { 1 },
                       doc = "crossover over the integrator's corner frequency" },
  force_limits = { "boolean", default = true, doc = "saturate each motor at its product's peak force" },
  settle_window = { "length", default = "10 nm", range = { 0 }, open = true,
                    doc = "settling window of e_x, e_y (and te_x, te_y) after a step" },
  settle_window_angle = { "angle", default = "10 nrad", range = { 0 }, open = true,
                          doc = "settling window of e_thz, te_thz" },
  bound = { "length", default = "100 um", range = { 0 }, open = true,
            doc = "|e| beyond this on x or y stops the run: servo unstable" },
  bound_angle = { "angle", default = "1 mrad", range = { 0 }, open = true, doc = "the same for θz" },
  axes = { "table", default = {}, doc = "per-axis settings", fields = {
    x = axis("x axis (the x motors' sum)", "m"),
    y = axis("y axis (the y motor)", "m"),
    thz = axis("yaw (the x motors' difference)", "rad"),
  } },
}

-- the overrides a topology template accepts beside its `servo` reference
-- (parameter `servo_options`): every field optional, none defaulted
local function optional(fields)
  local o = {}
  for k, e in pairs(fields) do
    local c = {}
    for kk, v in pairs(e) do if kk ~= "default" then c[kk] = v end end
    c.optional = true
    if c.fields then c.fields = optional(c.fields) end
    o[k] = c
  end
  return o
end

local T = {
  name = "servo",
  component = "servo",
  doc = "Servo: PID with a filtered derivative per axis (x, y, θz), from a bandwidth or explicit gains.",
  params = params,
}

T.options = { "table", optional = true, fields = optional(params),
              doc = "overrides of the servo's fields for this stage (e.g. measured = true_pose, bandwidth)" }

-- the library servo `spec` with the stage's overrides `opts` (nil allowed)
function T.merge(spec, opts)
  local s = {}
  for k, v in pairs(spec) do s[k] = v end
  s.axes = {}
  for _, a in ipairs { "x", "y", "thz" } do
    s.axes[a] = {}
    for k, v in pairs((spec.axes or {})[a] or {}) do s.axes[a][k] = v end
  end
  for k, v in pairs(opts or {}) do
    if k == "axes" then
      for a, t in pairs(v) do
        for kk, vv in pairs(t) do s.axes[a][kk] = vv end
      end
    else
      s[k] = v
    end
  end
  return s
end

-- describe(spec, available) -> the description's `servo` table: spec is the
-- merged servo, available = {x = bool, y = bool, thz = bool} the axes the
-- stage has motors for (control = "auto" follows it; "on" asks the kernel,
-- which names a missing motor)
function T.describe(spec, available)
  local axes = {}
  for _, a in ipairs { "x", "y", "thz" } do
    local ax = spec.axes[a] or {}
    local on = ax.control == "on" or ((ax.control or "auto") == "auto" and available[a])
    if on then
      local bound = a == "thz" and spec.bound_angle or spec.bound
      if ax.kp ~= nil then
        axes[a] = { kp = ax.kp, ki = ax.ki or 0, kd = ax.kd or 0, tau = ax.tau or 0, bound = bound }
      else
        axes[a] = { bandwidth = ax.bandwidth or spec.bandwidth, phase_margin = spec.phase_margin,
                    integrator_ratio = spec.integrator_ratio, bound = bound }
      end
      axes[a].notches = ax.notches
    end
  end
  return { mode = spec.mode, rate = spec.mode == "sampled" and spec.rate or nil, measured = spec.measured,
           axes = axes, settle_window = spec.settle_window, settle_window_angle = spec.settle_window_angle,
           force_limits = spec.force_limits }
end

return T
