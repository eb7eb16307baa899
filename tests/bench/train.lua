-- The generated N-body family of the scaling benchmark and its test
-- (tests/bench/bench_scaling.lua, tests/lua/test_scaling.lua): a train of N
-- carriages in a row along x on the same base and rails, each the
-- single-axis reference's carriage on its own 4 vertical and 4 side pads with
-- its own gravity, coupled to the one before by a flexure bushing through
-- their centres of mass; the first driven in x by one motor (which moves the
-- whole train: the force assignment counts every body that rides x), the
-- interferometer on it; one short move. Returns train(n) -> a model
-- description (docs/DUMP.md) for core.model.
local ns = require "nanostage"
local json = require "nanostage.json"

local base = ns.stage("single_axis_reference"):description()
local PITCH = 0.3 -- m between carriages along x

local function copy(v) return type(v) == "table" and json.decode(json.encode(v)) or v end

-- the description of a train of n carriages
local function train(n)
  local d = copy(base)
  local body0 = d.bodies[1]
  local markers0, elements0, surfaces0 = d.markers, d.elements, d.surfaces
  d.bodies, d.markers, d.elements, d.surfaces = {}, {}, {}, {}
  local function rename(s, k) return k == 1 and s or (s .. "_" .. k) end
  for k = 1, n do
    local b = copy(body0)
    b.name = rename(body0.name, k)
    b.r0 = { b.r0[1] - (k - 1) * PITCH, b.r0[2], b.r0[3] }
    d.bodies[k] = b
    if k == 1 then d.surfaces = copy(surfaces0) end
    for _, m in ipairs(markers0) do
      if m.body == body0.name and (k == 1 or not m.name:match "^motor") then
        local c = copy(m)
        c.name, c.body = rename(m.name, k), b.name
        d.markers[#d.markers + 1] = c
      elseif k == 1 then
        d.markers[#d.markers + 1] = copy(m)
      end
    end
    for _, e in ipairs(elements0) do
      if e.kind == "pad" then
        local c = copy(e)
        c.name, c.marker = rename(e.name, k), rename(e.marker, k)
        d.elements[#d.elements + 1] = c
      elseif e.kind == "gravity" then
        local c = copy(e)
        c.name, c.body = rename(e.name, k), b.name
        d.elements[#d.elements + 1] = c
      elseif k == 1 then
        d.elements[#d.elements + 1] = copy(e) -- the motor
      end
    end
    if k > 1 then -- the flexure to the carriage before, at the midpoint
      local prev = d.bodies[k - 1].name
      d.markers[#d.markers + 1] = { name = "flex_a_" .. k, body = prev, p = { -PITCH / 2, 0, 0 } }
      d.markers[#d.markers + 1] = { name = "flex_b_" .. k, body = b.name, p = { PITCH / 2, 0, 0 } }
      d.elements[#d.elements + 1] = { kind = "bushing", name = "flexure_" .. k, marker_a = "flex_a_" .. k,
        marker_b = "flex_b_" .. k, K = { 1e8, 1e8, 1e8, 2e4, 2e4, 1e4 }, C = { 424, 424, 424, 4.4, 0.93, 3.1 } }
    end
  end
  -- one short move: 5 mm at 0.1 m/s (1 m/s²), then 20 ms at rest
  d.trajectory.segments = {
    { kind = "dwell", duration = 0.01 },
    { kind = "move", axis = "x", distance = 0.005, vmax = 0.1, amax = 1, jmax = 0, role = "scan" },
    { kind = "dwell", duration = 0.02 },
  }
  return d
end

return train
