-- Stacked XY air-bearing stage: a base (clamped or on isolators), an x
-- carriage on vertical pads on the base plane and opposed side pads on a base
-- rail, a y carriage on top of it on vertical pads on the x carriage's top
-- plane and opposed side pads on a rail of the x carriage; one motor per axis
-- (x on the x carriage against the ground or base, y on the y carriage
-- against the x carriage); the H-type's 2 + 1 interferometer layout (X, Y1/Y2
-- on the base, the ground when clamped; long mirrors on the y carriage); builds the compiled-model description (docs/MODEL.md
-- §1-2, §4.2, §9) with the conventions of htype.lua, through nanostage.builder.
local B = require "nanostage.builder"

local offset = B.offset

-- a vertical pad group (vacuum preload) and a side pad group (opposed pairs)
local function vertical_group(pad_dx, pad_dy, preload)
  return B.group("four vertical pads, vacuum preload", B.vacuum(preload), {
    pad_dx = { "length", default = pad_dx, doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = pad_dy, doc = "pads at y = ±pad_dy" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dy = offset "group centre relative to the carriage's CoM, y",
  })
end

local function side_group(half_width, pad_d, across)
  return B.group("opposed side pads on both faces of the rail", B.opposed(), {
    rail_half_width = { "length", default = half_width, range = { 0 }, open = true,
                        doc = "the rail's faces are at " .. across .. " = ±rail_half_width" },
    pad_d = { "length", default = pad_d, doc = "pads at ±pad_d along the rail on each face" },
    dz = offset "pad height relative to the carriage's CoM",
  })
end

local params = {
  base = B.base { mass = "600 kg", inertia = { "30.0 kg.m2", "52.0 kg.m2", "78.0 kg.m2" }, com_z = "-110 mm",
                  isolator_x = "400 mm", isolator_y = "400 mm", isolator_z = "-220 mm" },
  x_carriage = B.body("25 kg", { "0.53 kg.m2", "0.35 kg.m2", "0.85 kg.m2" }, {
    com_z = { "length", default = "40 mm", doc = "CoM height above the base plane" },
    top_z = { "length", default = "80 mm", doc = "height of its top plane (the y carriage's guide)" },
  }, "x carriage (moves in x)"),
  y_carriage = B.body("10 kg", { "0.078 kg.m2", "0.078 kg.m2", "0.15 kg.m2" }, {
    com_z = { "length", default = "110 mm", doc = "CoM height above the base plane" },
  }, "y carriage (moves in x and y)"),
  x_vertical = vertical_group("150 mm", "180 mm", "100 N"),
  x_side = side_group("40 mm", "150 mm", "y"),
  y_vertical = vertical_group("100 mm", "100 mm", "120 N"),
  y_side = side_group("40 mm", "100 mm", "x"),
  drive = { "table", default = {}, doc = "motors and their acting points", fields = {
    x = { "table", default = {}, doc = "the x motor on the x carriage", fields = {
      motor = { "ref:motor", default = "ironless_x", doc = "motor product" },
      dy = offset "acting point relative to the x-moving group's CoM, y",
      dz = offset "acting point relative to the x-moving group's CoM, z",
      stator = { "enum", values = { "ground", "base" }, default = "ground", doc = "reaction frame or base" },
    } },
    y = { "table", default = {}, doc = "the y motor on the y carriage", fields = {
      motor = { "ref:motor", default = "ironless_y", doc = "motor product" },
      dx = offset "acting point relative to the y carriage's CoM, x",
      dz = offset "acting point relative to the y carriage's CoM, z",
      stator = { "enum", values = { "x_carriage", "ground", "base" }, default = "x_carriage",
                 doc = "where the reaction goes" },
    } },
  } },
  operating_point = { "table", default = {}, doc = "operating point O_t on the y carriage", fields = {
    dz = { "length", default = "50 mm", doc = "height above the y carriage's CoM" },
  } },
  metrology = B.metrology_2p1(
    "the H-type's 2 + 1 layout: interferometers on the base (the ground when clamped), long mirrors on the y carriage",
    "y carriage", "400 mm", "beyond the x carriage's -y edge"),
  pads = B.pad_options(),
  trajectory = B.trajectory "scan_step_scan",
  servo = B.servo "closed-loop control of x, y on the interferometers (docs/MODEL.md §4.5, docs/SERVO.md); absent: open loop",
  servo_options = B.servo_options(),
  solver = B.solver(),
}

local function build(p, ctx)
  local d = B.new(ctx, p.pads)

  -- bodies at their nominal CoMs (both carriages at x = y = 0)
  local base = d:base(p.base)
  local zx, zy, ztop = p.x_carriage.com_z, p.y_carriage.com_z, p.x_carriage.top_z
  d:body("x_carriage", p.x_carriage, { 0, 0, zx }, "x")
  d:body("y_carriage", p.y_carriage, { 0, 0, zy }, "xy")
  d:gravity()

  -- four vacuum-preloaded pads of `on` over plane z = zp of `guide`, carrying
  -- `carries` (kg) between them
  local function vertical(tag, param, on, guide, zp, carries)
    local g = p[param]
    local grp = d:pad_group(tag, g, { preload = "vacuum", carries = carries, pads = 4, who = param })
    local plane = d:surface(tag .. "_plane", guide, { 0, 0, zp }, { 1, 0, 0 }, { 0, 0, 1 })
    grp:corners("AB_" .. tag .. "_%d", on, plane, { g.dx - g.pad_dx, g.dx + g.pad_dx },
                { g.dy - g.pad_dy, g.dy + g.pad_dy }, zp + grp.h)
  end
  -- opposed pairs of `on` on the faces of a rail of `guide` at the CoM height
  -- zc of `on`; across 2: faces ±y (a rail along x), 1: faces ±x (along y)
  local function side(tag, param, on, guide, zc, across)
    local g = p[param]
    d:pad_group(tag, g, { preload = "opposed" }):rail(on, {
      guide = guide, across = across, half_width = g.rail_half_width, z = zc + g.dz,
      along = { -g.pad_d, g.pad_d }, surface = tag .. "_rail", pads = "AB_" .. tag .. "_%d" })
  end

  local mx, my = p.x_carriage.mass, p.y_carriage.mass
  vertical("xv", "x_vertical", "x_carriage", base, 0, mx + my)
  side("xs", "x_side", "x_carriage", base, zx, 2)
  vertical("yv", "y_vertical", "y_carriage", "x_carriage", ztop, my)
  side("ys", "y_side", "y_carriage", "x_carriage", zy, 1)

  d:isolators()

  -- motors: x on the x carriage at the x group's CoM height, y on the y
  -- carriage; closed loop on x, y
  local _, cg = d:centre_of_mass { "x_carriage", "y_carriage" }
  local x, y = p.drive.x, p.drive.y
  d:motor { name = "motor_x", on = "x_carriage", at = { 0, x.dy, cg[3] + x.dz }, axis = "x", stator = x.stator,
            motor = x.motor }
  d:motor { name = "motor_y", on = "y_carriage", at = { y.dx, 0, zy + y.dz }, axis = "y", stator = y.stator,
            motor = y.motor }
  d:servo(p.servo, p.servo_options, { x = true, y = true })

  -- metrology (docs/MODEL.md §3, §8), as the H-type's: X on a one-axis, Y1/Y2 on a
  -- two-axis interferometer on the base, long mirrors on the y carriage;
  -- measured = the least-squares solver on (x, y, θz), eq. 17 for this layout
  local o = { 0, 0, zy + p.operating_point.dz }
  local op = d:marker("O_t", "y_carriage", o)
  local sensors = d:metrology(p.metrology, {
    op = o, mirror_body = "y_carriage",
    interferometers = { { key = "x", name = "ifm_x", beam = "+x", channels = { "X" } },
                        { key = "y", name = "ifm_y", beam = "+y", channels = { "Y1", "Y2" } } },
    solver = { dofs = { "x", "y", "thz" } },
  })

  return d:finish {
    operating_point = op,
    sensors = sensors,
    metrology_body = base,
    trajectory = d:trajectory(p.trajectory),
    settings = p.solver,
  }
end

return {
  name = "stacked_xy",
  kind = "topology",
  doc = "Stacked XY stage: base, x carriage on its pads, y carriage on top of it, one motor per axis, 2 + 1 interferometers.",
  params = params,
  build = build,
}
