-- Environment: foundation (floor) vibration applied to the ground as a
-- spectral sum (docs/MODEL.md §4.3); the library kind `environment`.
local core = require "nanostage.core.units"

local DIRS = { "x", "y", "z", "rx", "ry", "rz" }
local function dir_fields(kind, doc)
  local f = {}
  for _, d in ipairs(DIRS) do f[d] = { kind, optional = true, doc = doc .. " in " .. d } end
  return f
end

local T = {
  name = "environment",
  component = "environment",
  doc = "Site conditions: floor vibration (spectral representation, seeded).",
  params = {
    vibration = { "table", default = {}, doc = "foundation vibration of the ground", fields = {
      preset = { "enum", values = { "none", "VC-A", "VC-B", "VC-C", "VC-D", "VC-E", "workshop", "office",
                                    "residential", "theatre", "custom" }, default = "none",
                 doc = "floor criterion (one-third-octave RMS velocity 1-80 Hz), or custom (quantity/shape/rms)" },
      quantity = { "enum", values = { "displacement", "velocity", "acceleration" }, default = "displacement",
                   doc = "custom: the quantity whose PSD is flat (white) or ∝ 1/f (proportional)" },
      shape = { "enum", values = { "white", "proportional" }, default = "white", doc = "custom: PSD shape" },
      band = { "list", of = { "frequency" }, n = 2, default = { "1 Hz", "80 Hz" }, doc = "custom: [f_min, f_max]" },
      rms = { "table", optional = true, doc = "custom: band RMS of the quantity per direction (m, m/s or m/s2; rad, rad/s or rad/s2); a number in SI or a quantity string",
              fields = dir_fields("string", "RMS") },
      scale = { "table", optional = true, doc = "factor on the RMS per direction (e.g. a preset's z)",
                fields = dir_fields("number", "factor") },
      n = { "integer", default = 400, range = { 1, 1024 }, doc = "frequencies per direction" },
      jitter = { "number", default = 0.5, range = { 0, 1 }, doc = "frequency jitter, fraction of the spacing" },
      seed = { "integer", default = 1, range = { 0 }, doc = "generator seed (xoshiro256**, docs/GENERATORS.md)" },
      ramp = { "time", default = "0.1 s", range = { 0 },
               doc = "onset window: the floor starts at rest at t = 0 and fades in smoothly over this time (0: a step of u(0) at t = 0)" },
    } },
  },
}

local UNIT = { displacement = { "m", "rad" }, velocity = { "m/s", "rad/s" }, acceleration = { "m/s2", "rad/s2" } }

-- the kernel vibration description (nslua_vibration_from_table, core.vibration)
-- of a validated environment, or nil for a ground at rest
function T.describe(env)
  local v = env.vibration or {}
  if v.preset == nil or v.preset == "none" then return nil end
  local d = { n = v.n, jitter = v.jitter, seed = v.seed, ramp = v.ramp }
  if v.preset ~= "custom" then
    d.preset = v.preset
  else
    d.quantity, d.shape, d.f_min, d.f_max = v.quantity, v.shape, v.band[1], v.band[2]
    d.rms = {}
    for i, k in ipairs(DIRS) do
      local x = v.rms and v.rms[k]
      if type(x) == "string" then
        local unit = UNIT[v.quantity][i <= 3 and 1 or 2]
        local val, err = core.units_to_si(x, unit)
        if not val then error(("environment vibration.rms.%s: %s"):format(k, err), 0) end
        x = val
      end
      d.rms[k] = x or 0
    end
  end
  if v.scale then
    d.scale = {}
    for _, k in ipairs(DIRS) do d.scale[k] = v.scale[k] or 1 end
  end
  return d
end

return T
