-- Plane-mirror interferometer (double pass, docs/MODEL.md §3.1-3.2): one, two or
-- three parallel measurement axes; the library kind `interferometer`. The
-- helpers give the description's channels and the frames of a beam along a
-- world axis (I's y = world +z for horizontal beams, docs/MODEL.md §8).
local M = {
  name = "plane_mirror",
  component = "interferometer",
  doc = "Plane-mirror interferometer: pass spacing, L_n, axes (1-3) and their spacing D_b.",
  params = {
    axes = { "integer", default = 1, range = { 1, 3 }, doc = "measurement axes (channels): 1, 2 or 3" },
    pass_spacing = { "length", default = "12.7 mm", range = { 0 },
                     doc = "distance of the two passes on the mirror (x_A = pass_spacing / 2 unless given)" },
    L_n = { "length", default = "25 mm", range = { 0 },
            doc = "output aperture to R, the image of the cube corner (the dead path inside the optics)" },
    beam_spacing = { "length", default = "19 mm", range = { 0 },
                     doc = "D_b: spacing of the measurement axes (axes 1, 2 at x_I = -/+ D_b/2; axis 3 at y_I = D_b)" },
    beam_diameter = { "length", default = "6 mm", range = { 0 }, doc = "beam diameter (the mirror's usable edge)" },
    x_A = { "length", optional = true, doc = "exit point A's offset from R's axis along x_I (default pass_spacing/2)" },
    y_A = { "length", default = "0 mm", doc = "exit point A's offset from R's axis along y_I" },
  },
}

-- rotation (row-major, columns x_I, y_I, z_I in W) of a frame whose z runs
-- along the world axis `beam` ("+x", "-x", "+y", "-y", "+z", "-z")
M.frames = {
  ["+x"] = { 0, 0, 1, 1, 0, 0, 0, 1, 0 },
  ["-x"] = { 0, 0, -1, -1, 0, 0, 0, 1, 0 },
  ["+y"] = { -1, 0, 0, 0, 0, 1, 0, 1, 0 },
  ["-y"] = { 1, 0, 0, 0, 0, -1, 0, 1, 0 },
  ["+z"] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 },
  ["-z"] = { 1, 0, 0, 0, -1, 0, 0, 0, -1 },
}

-- the axes' offsets (x_I, y_I) in the interferometer frame
function M.offsets(ifm, D_b)
  D_b = D_b or ifm.beam_spacing
  if ifm.axes == 1 then return { { 0, 0 } } end
  local o = { { -D_b / 2, 0 }, { D_b / 2, 0 } }
  if ifm.axes == 3 then o[3] = { 0, D_b } end
  return o
end

-- channels(ifm, names[, D_b]) -> the description's channel list for a validated
-- product, one name per axis; each channel's mirror sub-frame is its own offset,
-- so all channels share the mirror's extent
function M.channels(ifm, names, D_b)
  local offs = M.offsets(ifm, D_b)
  if #names ~= #offs then
    error(("interferometer with %d axes needs %d channel names, got %d"):format(ifm.axes, #offs, #names), 0)
  end
  local out = {}
  for i, o in ipairs(offs) do
    local sub = { p = { o[1], o[2], 0 } }
    out[i] = { name = names[i], L_n = ifm.L_n, x_A = ifm.x_A or ifm.pass_spacing / 2, y_A = ifm.y_A,
               sub = sub, mirror_sub = { p = { o[1], o[2], 0 } } }
  end
  return out
end

-- interferometer(ifm, spec) -> one entry of the description's
-- sensors.interferometers. spec: name, names (channel names), beam (world axis),
-- body, body_origin (the body frame's nominal world position), mirror_body,
-- mirror_origin, at (aperture I's nominal world position), distance (D_0),
-- mirror_half = {along x_M, along y_M} (the mirror's half size; the usable
-- extent is smaller by the beam radius), D_b (optional), roll (rad, about the
-- beam: x_I turns toward y_I; optional).
function M.interferometer(ifm, spec)
  local R0 = M.frames[spec.beam]
  if not R0 then error("interferometer '" .. spec.name .. "': unknown beam direction " .. tostring(spec.beam), 0) end
  local R = R0
  if spec.roll and spec.roll ~= 0 then
    -- R0 · Rz(roll), with exact zeros for multiples of 90°
    local c, s = math.cos(spec.roll), math.sin(spec.roll)
    if math.abs(c) < 1e-15 then c = 0 end
    if math.abs(s) < 1e-15 then s = 0 end
    R = {}
    for i = 0, 2 do
      local a, b, z = R0[3 * i + 1], R0[3 * i + 2], R0[3 * i + 3]
      R[3 * i + 1], R[3 * i + 2], R[3 * i + 3] = a * c + b * s, -a * s + b * c, z
    end
  end
  local z = { R[3], R[6], R[9] }
  local at, b, mb = spec.at, spec.body_origin, spec.mirror_origin
  local mw = { at[1] + spec.distance * z[1], at[2] + spec.distance * z[2], at[3] + spec.distance * z[3] }
  local r = ifm.beam_diameter / 2
  local half = spec.mirror_half or { 0, 0 }
  local function usable(h) return h > 0 and math.max(h - r, 1e-6) or 0 end
  return {
    name = spec.name,
    body = spec.body,
    pose = { p = { at[1] - b[1], at[2] - b[2], at[3] - b[3] }, R = R },
    mirror = { body = spec.mirror_body, pose = { p = { mw[1] - mb[1], mw[2] - mb[2], mw[3] - mb[3] }, R = R },
               half_x = usable(half[1]), half_y = usable(half[2]) },
    channels = M.channels(ifm, spec.names, spec.D_b),
  }
end

return M
