-- Single-axis air-bearing slide: a base (clamped or on isolators), a carriage
-- moving in x on four vacuum-preloaded vertical pads and on two opposed side
-- pad pairs straddling a rail, one linear motor along x, an operating point,
-- one x interferometer on the base (the ground when clamped) with its mirror
-- on the carriage; builds the compiled-model description (docs/MODEL.md §1-2, §4.2, §9) with the
-- conventions of htype.lua, through nanostage.builder.
local B = require "nanostage.builder"

local offset = B.offset

local params = {
  base = B.base { mass = "400 kg", inertia = { "13.3 kg.m2", "28.3 kg.m2", "39.0 kg.m2" }, com_z = "-100 mm",
                  isolator_x = "400 mm", isolator_y = "250 mm", isolator_z = "-200 mm" },
  carriage = B.body("15 kg", { "0.086 kg.m2", "0.12 kg.m2", "0.19 kg.m2" }, {
    com_z = { "length", default = "50 mm", doc = "CoM height above the guide plane" },
  }, "carriage (moves in x)"),
  vertical = B.group("four vertical pads on the base plane, vacuum preload", B.vacuum "100 N", {
    pad_dx = { "length", default = "110 mm", doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = "90 mm", doc = "pads at y = ±pad_dy" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dy = offset "group centre relative to the carriage's CoM, y",
  }),
  side = B.group("opposed side pads on both faces of the rail (y and yaw)", B.opposed(), {
    rail_half_width = { "length", default = "40 mm", range = { 0 }, open = true,
                        doc = "the rail's faces are at y = ±rail_half_width" },
    pad_dx = { "length", default = "90 mm", doc = "pads at x = ±pad_dx on each face" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dz = offset "pad height relative to the carriage's CoM",
  }),
  drive = { "table", default = {}, doc = "the x motor and its acting point", fields = {
    motor = { "ref:motor", default = "ironless_x", doc = "motor product" },
    dy = offset "acting point relative to the carriage's CoM, y",
    dz = offset "acting point relative to the carriage's CoM, z",
    stator = { "enum", values = { "ground", "base" }, default = "ground", doc = "reaction frame or base" },
  } },
  operating_point = { "table", default = {}, doc = "operating point O_t on the carriage", fields = {
    dz = { "length", default = "60 mm", doc = "height above the carriage's CoM" },
  } },
  metrology = B.metrology(
    "one interferometer on the base (the ground when clamped), its mirror on the carriage", {
    x = B.interferometer("+x", {
      doc = "channel X: beam along +x onto a mirror on the carriage's -x side", interferometer = "plane_mirror_1axis",
      product_doc = "one-axis product", distance = "250 mm", mirror_offset = "150 mm", mirror_length = "250 mm",
      mirror_height = "30 mm",
      cross_doc = { dy = "beam's y relative to the operating point (an Abbe offset for yaw)",
                    dz = "beam height relative to the operating point (an Abbe offset for pitch)" } }),
  }),
  pads = B.pad_options(),
  trajectory = B.trajectory("single_axis_scan", "the motion (x moves only)"),
  servo = B.servo "closed-loop control of x on the interferometer (docs/MODEL.md §4.5, docs/SERVO.md); absent: open loop",
  servo_options = B.servo_options(),
  solver = B.solver(),
}

local function build(p, ctx)
  local d = B.new(ctx, p.pads)

  -- bodies at their nominal CoMs (the carriage at x = 0)
  local base = d:base(p.base)
  local zc = p.carriage.com_z
  d:body("carriage", p.carriage, { 0, 0, zc }, "x")
  d:gravity()

  -- vertical pads: the carriage's weight and the vacuum preload
  local v = p.vertical
  local gv = d:pad_group("vertical", v, { preload = "vacuum", carries = p.carriage.mass, pads = 4 })
  local plane = d:surface("base_plane", base, { 0, 0, 0 }, { 1, 0, 0 }, { 0, 0, 1 })
  gv:corners("AB_v_%d", "carriage", plane, { v.dx - v.pad_dx, v.dx + v.pad_dx }, { v.dy - v.pad_dy, v.dy + v.pad_dy },
             gv.h)

  -- side pads: opposed pairs on the rail's ±y faces; the clearance sets the gaps
  local s = p.side
  d:pad_group("side", s, { preload = "opposed" }):rail("carriage", {
    guide = base, across = 2, half_width = s.rail_half_width, z = zc + s.dz,
    along = { s.dx - s.pad_dx, s.dx + s.pad_dx }, surface = "rail", pads = "AB_s_%d" })

  d:isolators()

  -- the motor along x; closed loop on x
  local dr = p.drive
  d:motor { name = "motor_x", on = "carriage", at = { 0, dr.dy, zc + dr.dz }, axis = "x", stator = dr.stator,
            motor = dr.motor }
  d:servo(p.servo, p.servo_options, { x = true })

  -- metrology (docs/MODEL.md §3, §8): X on a one-axis interferometer on the base,
  -- the mirror on the carriage; measured x = X
  local o = { 0, 0, zc + p.operating_point.dz }
  local op = d:marker("O_t", "carriage", o)
  local sensors = d:metrology(p.metrology, {
    op = o, mirror_body = "carriage",
    interferometers = { { key = "x", name = "ifm_x", beam = "+x", channels = { "X" } } },
    solver = { dofs = { "x" } },
  })

  return d:finish {
    operating_point = op,
    sensors = sensors,
    metrology_body = base,
    trajectory = d:trajectory(p.trajectory, { x = true }, "a single-axis slide moves only x"),
    settings = p.solver,
  }
end

return {
  name = "single_axis",
  kind = "topology",
  doc = "Air-bearing slide: base, carriage on vertical and side pad groups, one motor along x, one x interferometer.",
  params = params,
  build = build,
}
