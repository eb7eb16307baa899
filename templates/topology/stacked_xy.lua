-- Stacked XY air-bearing stage: a base (clamped or on isolators), an x
-- carriage on vertical pads on the base plane and opposed side pads on a base
-- rail, a y carriage on top of it on vertical pads on the x carriage's top
-- plane and opposed side pads on a rail of the x carriage; one motor per axis
-- (x on the x carriage against the ground or base, y on the y carriage
-- against the x carriage); builds the compiled-model description (MODEL.md
-- §1-2, §4.2, §9) with the conventions of htype.lua.
local aerostatic = require "nanostage.templates.aerostatic"
local trajectory = require "nanostage.templates.trajectory"
local servo = require "nanostage.templates.servo"

local G = 9.80665

local function body(mass, inertia, extra, doc)
  local f = {
    mass = { "mass", default = mass, range = { 0 }, open = true, doc = "mass of the " .. doc },
    inertia = { "inertia", n = 3, default = inertia, doc = "principal inertia about the CoM (x, y, z) of the " .. doc },
  }
  for k, v in pairs(extra or {}) do f[k] = v end
  return { "table", default = {}, doc = doc, fields = f }
end

local function offset(doc) return { "length", default = "0 mm", doc = doc } end

-- a vertical pad group (vacuum preload) and a side pad group (opposed pairs)
local function vertical_group(pad_dx, pad_dy, preload)
  return { "table", default = {}, doc = "four vertical pads, vacuum preload", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    preload = { "force", default = preload, range = { 0 }, doc = "vacuum preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the vacuum preload per pad" },
    pad_dx = { "length", default = pad_dx, doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = pad_dy, doc = "pads at y = ±pad_dy" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dy = offset "group centre relative to the carriage's CoM, y",
  } }
end

local function side_group(half_width, pad_d, across)
  return { "table", default = {}, doc = "opposed side pads on both faces of the rail", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    gap = { "length", default = "8 um", range = { 0 }, open = true, doc = "design film thickness of each side" },
    gap_error = { "length", default = "0 um", doc = "error of the total clearance (initial film thickness)" },
    rail_half_width = { "length", default = half_width, range = { 0 }, open = true,
                        doc = "the rail's faces are at " .. across .. " = ±rail_half_width" },
    pad_d = { "length", default = pad_d, doc = "pads at ±pad_d along the rail on each face" },
    dz = offset "pad height relative to the carriage's CoM",
  } }
end

local params = {
  base = body("600 kg", { "30.0 kg.m2", "52.0 kg.m2", "78.0 kg.m2" }, {
    mount = { "enum", values = { "clamped", "isolated" }, default = "clamped",
              doc = "clamped to the ground, or on its isolators" },
    com_z = { "length", default = "-110 mm", doc = "CoM height (the guide plane is z = 0)" },
    isolator = { "ref:isolator", default = "pneumatic_1p5hz", doc = "isolator product" },
    isolator_x = { "length", default = "400 mm", range = { 0 }, open = true, doc = "isolators at x = ±isolator_x" },
    isolator_y = { "length", default = "400 mm", range = { 0 }, open = true, doc = "isolators at y = ±isolator_y" },
    isolator_z = { "length", default = "-220 mm", doc = "height of the isolators' acting points" },
  }, "granite base"),
  x_carriage = body("25 kg", { "0.53 kg.m2", "0.35 kg.m2", "0.85 kg.m2" }, {
    com_z = { "length", default = "40 mm", doc = "CoM height above the base plane" },
    top_z = { "length", default = "80 mm", doc = "height of its top plane (the y carriage's guide)" },
  }, "x carriage (moves in x)"),
  y_carriage = body("10 kg", { "0.078 kg.m2", "0.078 kg.m2", "0.15 kg.m2" }, {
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
  pads = { "table", default = {}, doc = "options of every pad", fields = {
    direction = { "enum", values = { "nominal", "surface" }, default = "nominal",
                  doc = "force along the guide's nominal normal (the paper) or its current one" },
    model = { "enum", values = { "nonlinear", "constant" }, default = "nonlinear",
              doc = "bearing model, or its constant-stiffness equivalent at the rated gap" },
  } },
  trajectory = { "ref:trajectory", default = "scan_step_scan", doc = "the motion" },
  servo = { "ref:servo", optional = true,
            doc = "closed-loop control (MODEL.md §4.5, docs/SERVO.md); this stage has no interferometers, so the "
               .. "servo reads the true pose unless servo_options.measured says otherwise; absent: open loop" },
  servo_options = servo.options,
  solver = { "table", default = {}, doc = "integration settings", fields = {
    integrator = { "enum", values = { "bdf_dense", "bdf_klu", "adams", "erk", "erk6" }, default = "adams",
                   doc = "SUNDIALS integrator" },
    rtol = { "dimensionless", default = 1e-8, range = { 0 }, open = true, doc = "relative tolerance" },
    atol_pos = { "length", default = "1e-13 m", range = { 0 }, open = true, doc = "absolute tolerance, positions" },
    atol_ang = { "angle", default = "1e-13 rad", range = { 0 }, open = true, doc = "absolute tolerance, angles" },
    atol_vel = { "velocity", default = "1e-10 m/s", range = { 0 }, open = true, doc = "absolute tolerance, velocities" },
    atol_omega = { "dimensionless", default = 1e-10, range = { 0 }, open = true,
                   doc = "absolute tolerance, angular velocities (rad/s)" },
    sample_rate = { "frequency", default = "10 kHz", range = { 0 }, open = true, doc = "output sample rate" },
  } },
}

-- isolators at the base's corners: stiffness from each one's share of the
-- mass, static wrenches balancing the nominal pose (minimum norm), as htype
local function isolators(d, p, ctx, marker, element)
  local iso = ctx.load("isolator", p.base.isolator)
  local mtot, cmx, cmy = 0, 0, 0
  for _, bd in ipairs(d.bodies) do
    mtot, cmx, cmy = mtot + bd.mass, cmx + bd.mass * bd.r0[1], cmy + bd.mass * bd.r0[2]
  end
  cmx, cmy = cmx / mtot, cmy / mtot
  local pts = {}
  for _, sx in ipairs { -1, 1 } do
    for _, sy in ipairs { -1, 1 } do
      pts[#pts + 1] = { sx * p.base.isolator_x, sy * p.base.isolator_y, p.base.isolator_z }
    end
  end
  local A = { {}, {}, {} }
  for i, q in ipairs(pts) do A[1][i], A[2][i], A[3][i] = 1, q[2] - cmy, q[1] - cmx end
  local N = {}
  for r = 1, 3 do
    N[r] = {}
    for c = 1, 3 do
      local s = 0
      for i = 1, #pts do s = s + A[r][i] * A[c][i] end
      N[r][c] = s
    end
  end
  local lam = ctx.solve3(N, { mtot * G, 0, 0 })
  local share = mtot / #pts
  local kz = share * (2 * math.pi * iso.frequency_z) ^ 2
  local kxy = share * (2 * math.pi * iso.frequency_xy) ^ 2
  local function c(k) return 2 * iso.damping_ratio * math.sqrt(k * share) end
  for i, q in ipairs(pts) do
    local F = lam[1] * A[1][i] + lam[2] * A[2][i] + lam[3] * A[3][i]
    local n = ("isolator_%d"):format(i)
    element { kind = "bushing", name = n, marker_a = marker(n .. "_base", "base", q),
              marker_b = marker(n .. "_ground", "ground", q), K = { kxy, kxy, kz, 0, 0, 0 },
              C = { c(kxy), c(kxy), c(kz), 0, 0, 0 }, W0 = { 0, 0, F, 0, 0, 0 } }
  end
end

local function build(p, ctx)
  local d = { bodies = {}, markers = {}, surfaces = {}, elements = {} }
  local r0 = { ground = { 0, 0, 0 } }
  local function add_body(name, b, pos, rides)
    d.bodies[#d.bodies + 1] = { name = name, mass = b.mass, inertia = b.inertia, r0 = pos, rides = rides }
    r0[name] = pos
  end
  local function marker(name, on, w)
    local o = r0[on]
    d.markers[#d.markers + 1] = { name = name, body = on, p = { w[1] - o[1], w[2] - o[2], w[3] - o[3] } }
    return name
  end
  local function surface(name, on, w, u, n)
    local o = r0[on]
    d.surfaces[#d.surfaces + 1] = { name = name, body = on, o = { w[1] - o[1], w[2] - o[2], w[3] - o[3] }, u = u, n = n }
    return name
  end
  local function element(e) d.elements[#d.elements + 1] = e end
  local function pad_load(bearing, hr)
    local load = aerostatic.load(bearing)
    if p.pads.model == "constant" then load = aerostatic.equivalent(load, hr) end
    return load
  end
  local function pad(name, bearing, load, mk, sf, h0, preload)
    element { kind = "pad", name = name, marker = mk, surface = sf, load = load, h0 = h0, preload = preload,
              c = bearing.damping, hmin = bearing.h_min, direction = p.pads.direction }
  end

  -- bodies at their nominal CoMs (both carriages at x = y = 0)
  local isolated = p.base.mount == "isolated"
  local base = isolated and "base" or "ground"
  local zx, zy, ztop = p.x_carriage.com_z, p.y_carriage.com_z, p.x_carriage.top_z
  if isolated then add_body("base", p.base, { 0, 0, p.base.com_z }, "") end
  add_body("x_carriage", p.x_carriage, { 0, 0, zx }, "x")
  add_body("y_carriage", p.y_carriage, { 0, 0, zy }, "xy")
  for _, b in ipairs(d.bodies) do
    element { kind = "gravity", name = "gravity_" .. b.name, body = b.name }
  end
  local rated = {}

  -- four vacuum-preloaded pads of `on` over plane z = zp of `guide`,
  -- carrying weight W per pad
  local function vertical(tag, g, on, guide, zp, W)
    local b = ctx.load("bearing", g.bearing)
    local h = aerostatic.rated_gap(aerostatic.load(b), W + g.preload, function() return 0 end)
    rated[tag] = h
    local sf = surface(tag .. "_plane", guide, { 0, 0, zp }, { 1, 0, 0 }, { 0, 0, 1 })
    local load = pad_load(b, h)
    for i, px in ipairs { -g.pad_dx, g.pad_dx } do
      for j, py in ipairs { -g.pad_dy, g.pad_dy } do
        local n = ("AB_%s_%d"):format(tag, 2 * (i - 1) + j)
        pad(n, b, load, marker(n, on, { g.dx + px, g.dy + py, zp + h }), sf, h,
            { kind = "constant", P0 = g.preload + g.preload_error })
      end
    end
  end
  -- opposed pairs of `on` on the faces of a rail of `guide`; axis 2: faces ±y
  -- (a rail along x), axis 1: faces ±x (a rail along y)
  local function side(tag, g, on, guide, zc, across)
    local b = ctx.load("bearing", g.bearing)
    rated[tag] = g.gap
    local h = g.gap + g.gap_error / 2
    local hw, z = g.rail_half_width, zc + g.dz
    local load, k = pad_load(b, g.gap), 0
    for _, s in ipairs { 1, -1 } do
      local o, n, u = { 0, 0, z }, { 0, 0, 0 }, across == 2 and { 1, 0, 0 } or { 0, 1, 0 }
      o[across], n[across] = s * hw, s
      local sf = surface(("%s_rail_%s"):format(tag, s > 0 and "pos" or "neg"), guide, o, u, n)
      for _, pd in ipairs { -g.pad_d, g.pad_d } do
        k = k + 1
        local w = { 0, 0, z }
        w[across], w[3 - across] = s * (hw + h), pd
        local nm = ("AB_%s_%d"):format(tag, k)
        pad(nm, b, load, marker(nm, on, w), sf, h, { kind = "none" })
      end
    end
  end

  local mx, my = p.x_carriage.mass, p.y_carriage.mass
  vertical("xv", p.x_vertical, "x_carriage", base, 0, (mx + my) * G / 4)
  side("xs", p.x_side, "x_carriage", base, zx, 2)
  vertical("yv", p.y_vertical, "y_carriage", "x_carriage", ztop, my * G / 4)
  side("ys", p.y_side, "y_carriage", "x_carriage", zy, 1)

  if isolated then isolators(d, p, ctx, marker, element) end

  -- motors: x on the x carriage at the x group's CoM height, y on the y carriage
  local zg = (mx * zx + my * zy) / (mx + my)
  local x, y = p.drive.x, p.drive.y
  ctx.load("motor", x.motor)
  ctx.load("motor", y.motor)
  element { kind = "actuator", name = "motor_x", marker = marker("motor_x", "x_carriage", { 0, x.dy, zg + x.dz }),
            stator = x.stator == "base" and base or "ground", dir = { 1, 0, 0 }, axis = "x" }
  local ys = y.stator == "base" and base or y.stator
  element { kind = "actuator", name = "motor_y", marker = marker("motor_y", "y_carriage", { y.dx, 0, zy + y.dz }),
            stator = ys, dir = { 0, 1, 0 }, axis = "y" }

  -- closed loop: no interferometers here, so the true pose unless asked otherwise
  if p.servo then
    local sv = servo.merge(ctx.load("servo", p.servo), p.servo_options)
    if not (p.servo_options and p.servo_options.measured) then sv.measured = "true_pose" end
    d.servo = servo.describe(sv, { x = true, y = true })
    if sv.force_limits then
      for _, e in ipairs(d.elements) do
        if e.kind == "actuator" then e.limit = ctx.load("motor", e.axis == "x" and x.motor or y.motor).peak_force end
      end
    end
  end
  d.operating_point = marker("O_t", "y_carriage", { 0, 0, zy + p.operating_point.dz })
  d.metrology_body = base
  d.trajectory = trajectory.describe(ctx.load("trajectory", p.trajectory))
  d.settings = p.solver
  d.rated_gaps = rated
  return d
end

return {
  name = "stacked_xy",
  kind = "topology",
  doc = "Stacked XY stage: base, x carriage on its pads, y carriage on top of it, one motor per axis.",
  params = params,
  build = build,
}
