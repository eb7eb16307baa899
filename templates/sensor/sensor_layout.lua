-- A metrology layout: interferometers (library products) at positions
-- relative to the operating point, their mirrors on the measured body, and the
-- least-squares displacement solver over their channels (docs/MODEL.md §3.3); the
-- library kind `sensor_layout`. describe() turns it into the description's
-- `sensors` section.
local plane_mirror = require "nanostage.templates.plane_mirror"

local M = {
  name = "sensor_layout",
  component = "sensor_layout",
  doc = "Interferometer layout: products, beam directions, positions and the measured DOFs.",
  params = {
    interferometers = { "list", required = true, doc = "the interferometers", of = { "table", fields = {
      name = { "string", required = true, doc = "interferometer name" },
      product = { "ref:interferometer", required = true, doc = "interferometer product" },
      beam = { "enum", values = { "+x", "-x", "+y", "-y", "+z", "-z" }, required = true,
               doc = "world direction of the beam toward the mirror" },
      position = { "length", n = 3, required = true,
                   doc = "R's axis (axis offsets measured from it) at the mirror, relative to the operating point" },
      roll = { "angle", default = "0 rad", doc = "roll about the beam (90 deg: the axes' spacing turns from x_I to y_I)" },
      distance = { "length", default = "200 mm", range = { 0 }, open = true, doc = "D_0: aperture to mirror" },
      channels = { "list", required = true, of = { "string" }, doc = "channel names, one per axis" },
      mirror_half = { "length", n = 2, default = { "50 mm", "50 mm" }, doc = "mirror half size along x_M, y_M" },
    } } },
    dofs = { "list", required = true, of = { "enum", values = { "x", "y", "z", "thx", "thy", "thz" } },
             doc = "measured DOFs" },
  },
}

-- describe(layout, ctx, place) -> sensors description. place: mount body and
-- its nominal origin, mirror body and its nominal origin, and the operating
-- point's nominal world position: {body, body_origin, mirror_body,
-- mirror_origin, op}
function M.describe(layout, ctx, place)
  local ifms, names = {}, {}
  for i, e in ipairs(layout.interferometers) do
    local prod = ctx.load("interferometer", e.product)
    local z = { plane_mirror.frames[e.beam][3], plane_mirror.frames[e.beam][6], plane_mirror.frames[e.beam][9] }
    local o = place.op
    local hit = { o[1] + e.position[1], o[2] + e.position[2], o[3] + e.position[3] }
    ifms[i] = plane_mirror.interferometer(prod, {
      name = e.name, names = e.channels, beam = e.beam, body = place.body, body_origin = place.body_origin,
      mirror_body = place.mirror_body, mirror_origin = place.mirror_origin, distance = e.distance,
      at = { hit[1] - e.distance * z[1], hit[2] - e.distance * z[2], hit[3] - e.distance * z[3] },
      mirror_half = e.mirror_half, roll = e.roll })
    for _, c in ipairs(e.channels) do names[#names + 1] = c end
  end
  return { interferometers = ifms, solver = { channels = names, dofs = layout.dofs } }
end

return M
