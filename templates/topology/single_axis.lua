-- Single-axis air-bearing slide: a base (clamped or on isolators), a carriage
-- moving in x on four vacuum-preloaded vertical pads and on two opposed side
-- pad pairs straddling a rail, one linear motor along x, an operating point;
-- builds the compiled-model description (MODEL.md §1-2, §4.2, §9) with the
-- conventions of htype.lua.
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

local params = {
  base = body("400 kg", { "13.3 kg.m2", "28.3 kg.m2", "39.0 kg.m2" }, {
    mount = { "enum", values = { "clamped", "isolated" }, default = "clamped",
              doc = "clamped to the ground, or on its isolators" },
    com_z = { "length", default = "-100 mm", doc = "CoM height (the guide plane is z = 0)" },
    isolator = { "ref:isolator", default = "pneumatic_1p5hz", doc = "isolator product" },
    isolator_x = { "length", default = "400 mm", range = { 0 }, open = true, doc = "isolators at x = ±isolator_x" },
    isolator_y = { "length", default = "250 mm", range = { 0 }, open = true, doc = "isolators at y = ±isolator_y" },
    isolator_z = { "length", default = "-200 mm", doc = "height of the isolators' acting points" },
  }, "granite base"),
  carriage = body("15 kg", { "0.086 kg.m2", "0.12 kg.m2", "0.19 kg.m2" }, {
    com_z = { "length", default = "50 mm", doc = "CoM height above the guide plane" },
  }, "carriage (moves in x)"),
  vertical = { "table", default = {}, doc = "four vertical pads on the base plane, vacuum preload", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    preload = { "force", default = "100 N", range = { 0 }, doc = "vacuum preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the vacuum preload per pad" },
    pad_dx = { "length", default = "110 mm", doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = "90 mm", doc = "pads at y = ±pad_dy" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dy = offset "group centre relative to the carriage's CoM, y",
  } },
  side = { "table", default = {}, doc = "opposed side pads on both faces of the rail (y and yaw)", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    gap = { "length", default = "8 um", range = { 0 }, open = true, doc = "design film thickness of each side" },
    gap_error = { "length", default = "0 um", doc = "error of the total clearance (initial film thickness)" },
    rail_half_width = { "length", default = "40 mm", range = { 0 }, open = true,
                        doc = "the rail's faces are at y = ±rail_half_width" },
    pad_dx = { "length", default = "90 mm", doc = "pads at x = ±pad_dx on each face" },
    dx = offset "group centre relative to the carriage's CoM, x",
    dz = offset "pad height relative to the carriage's CoM",
  } },
  drive = { "table", default = {}, doc = "the x motor and its acting point", fields = {
    motor = { "ref:motor", default = "ironless_x", doc = "motor product" },
    dy = offset "acting point relative to the carriage's CoM, y",
    dz = offset "acting point relative to the carriage's CoM, z",
    stator = { "enum", values = { "ground", "base" }, default = "ground", doc = "reaction frame or base" },
  } },
  operating_point = { "table", default = {}, doc = "operating point O_t on the carriage", fields = {
    dz = { "length", default = "60 mm", doc = "height above the carriage's CoM" },
  } },
  pads = { "table", default = {}, doc = "options of every pad", fields = {
    direction = { "enum", values = { "nominal", "surface" }, default = "nominal",
                  doc = "force along the guide's nominal normal (the paper) or its current one" },
    model = { "enum", values = { "nonlinear", "constant" }, default = "nonlinear",
              doc = "bearing model, or its constant-stiffness equivalent at the rated gap" },
  } },
  trajectory = { "ref:trajectory", default = "single_axis_scan", doc = "the motion (x moves only)" },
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

  -- bodies at their nominal CoMs (the carriage at x = 0)
  local isolated = p.base.mount == "isolated"
  local base = isolated and "base" or "ground"
  local zc = p.carriage.com_z
  if isolated then add_body("base", p.base, { 0, 0, p.base.com_z }, "") end
  add_body("carriage", p.carriage, { 0, 0, zc }, "x")
  for _, b in ipairs(d.bodies) do
    element { kind = "gravity", name = "gravity_" .. b.name, body = b.name }
  end
  local rated = {}

  -- vertical pads: the carriage's weight and the vacuum preload
  do
    local g = p.vertical
    local b = ctx.load("bearing", g.bearing)
    local W = p.carriage.mass * G / 4
    local h = aerostatic.rated_gap(aerostatic.load(b), W + g.preload, function() return 0 end)
    rated.vertical = h
    local sf = surface("base_plane", base, { 0, 0, 0 }, { 1, 0, 0 }, { 0, 0, 1 })
    local load = pad_load(b, h)
    for i, px in ipairs { -g.pad_dx, g.pad_dx } do
      for j, py in ipairs { -g.pad_dy, g.pad_dy } do
        local n = ("AB_v_%d"):format(2 * (i - 1) + j)
        pad(n, b, load, marker(n, "carriage", { g.dx + px, g.dy + py, h }), sf, h,
            { kind = "constant", P0 = g.preload + g.preload_error })
      end
    end
  end

  -- side pads: opposed pairs on the rail's ±y faces; the clearance sets the gaps
  do
    local g = p.side
    local b = ctx.load("bearing", g.bearing)
    rated.side = g.gap
    local h = g.gap + g.gap_error / 2
    local hw, z = g.rail_half_width, zc + g.dz
    local load, k = pad_load(b, g.gap), 0
    for _, s in ipairs { 1, -1 } do
      local sf = surface(s > 0 and "rail_pos" or "rail_neg", base, { 0, s * hw, z }, { 1, 0, 0 }, { 0, s, 0 })
      for _, px in ipairs { -g.pad_dx, g.pad_dx } do
        k = k + 1
        local n = ("AB_s_%d"):format(k)
        pad(n, b, load, marker(n, "carriage", { g.dx + px, s * (hw + h), z }), sf, h, { kind = "none" })
      end
    end
  end

  if isolated then isolators(d, p, ctx, marker, element) end

  -- the motor along x
  local dr = p.drive
  ctx.load("motor", dr.motor)
  element { kind = "actuator", name = "motor_x", marker = marker("motor_x", "carriage", { 0, dr.dy, zc + dr.dz }),
            stator = dr.stator == "base" and base or "ground", dir = { 1, 0, 0 }, axis = "x" }

  -- closed loop: no interferometers here, so the true pose unless asked otherwise
  if p.servo then
    local sv = servo.merge(ctx.load("servo", p.servo), p.servo_options)
    if not (p.servo_options and p.servo_options.measured) then sv.measured = "true_pose" end
    d.servo = servo.describe(sv, { x = true })
    if sv.force_limits then
      for _, e in ipairs(d.elements) do
        if e.kind == "actuator" then e.limit = ctx.load("motor", dr.motor).peak_force end
      end
    end
  end
  d.operating_point = marker("O_t", "carriage", { 0, 0, zc + p.operating_point.dz })
  d.metrology_body = base
  local tr = ctx.load("trajectory", p.trajectory)
  for i, s in ipairs(tr.segments) do
    if s.kind == "move" and s.axis ~= "x" then
      error(("trajectory '%s' segment %d moves %s: a single-axis slide moves only x"):format(p.trajectory, i, s.axis), 0)
    end
  end
  d.trajectory = trajectory.describe(tr)
  d.settings = p.solver
  d.rated_gaps = rated
  return d
end

return {
  name = "single_axis",
  kind = "topology",
  doc = "Air-bearing slide: base, carriage on vertical and side pad groups, one motor along x.",
  params = params,
  build = build,
}
