-- Trajectory: moves and dwells on the axes x and y with phase roles
-- (docs/MODEL.md §4.1); the library kind `trajectory`.
local T = {
  name = "trajectory",
  component = "trajectory",
  doc = "Sequence of trapezoidal or jerk-limited moves and dwells on x and y.",
  params = {
    settle = { "time", default = "0.5 s", range = { 0 }, doc = "settle window T_pe after a step" },
    segments = { "list", required = true, doc = "moves and dwells, in order", of = { "table", fields = {
      kind = { "enum", values = { "move", "dwell" }, required = true, doc = "segment kind" },
      axis = { "enum", values = { "x", "y" }, optional = true, doc = "axis of a move" },
      distance = { "length", optional = true, doc = "signed distance of a move" },
      vmax = { "velocity", optional = true, range = { 0 }, open = true, doc = "velocity limit" },
      amax = { "acceleration", optional = true, range = { 0 }, open = true, doc = "acceleration limit" },
      jmax = { "jerk", default = 0, range = { 0 }, doc = "jerk limit (0: trapezoidal)" },
      role = { "enum", values = { "scan", "step" }, default = "scan", doc = "phase role of a move" },
      duration = { "time", optional = true, range = { 0 }, doc = "length of a dwell" },
    } } },
  },
}

local MAX_SEGMENTS = 64 -- NS_TRAJ_MAX_SEGMENTS (kernel/include/ns_trajectory.h)

-- what one field's schema cannot say (library.register_kind): the fields each
-- segment kind needs, the kernel's segment limit, moves of non-zero length.
-- Returns {path, message} pairs.
function T.check(tr)
  local out = {}
  if #tr.segments > MAX_SEGMENTS then
    out[#out + 1] = { { "segments" }, ("%d segments; at most %d"):format(#tr.segments, MAX_SEGMENTS) }
  end
  for i, s in ipairs(tr.segments) do
    local need = s.kind == "move" and { "axis", "distance", "vmax", "amax" } or { "duration" }
    for _, k in ipairs(need) do
      if s[k] == nil then out[#out + 1] = { { "segments", i }, ("a %s needs '%s'"):format(s.kind, k) } end
    end
    if s.kind == "move" and s.distance == 0 then
      out[#out + 1] = { { "segments", i, "distance" }, "a move needs a non-zero distance" }
    end
  end
  return out
end

-- the kernel description of a validated trajectory
function T.describe(tr)
  local segs = {}
  for i, s in ipairs(tr.segments) do
    if s.kind == "move" then
      for _, k in ipairs { "axis", "distance", "vmax", "amax" } do
        if s[k] == nil then error(("trajectory segment %d: a move needs '%s'"):format(i, k), 0) end
      end
      segs[i] = { kind = "move", axis = s.axis, distance = s.distance, vmax = s.vmax, amax = s.amax,
                  jmax = s.jmax, role = s.role }
    else
      if s.duration == nil then error(("trajectory segment %d: a dwell needs 'duration'"):format(i), 0) end
      segs[i] = { kind = "dwell", duration = s.duration }
    end
  end
  return { t_pe = tr.settle, segments = segs }
end

return T
