-- H-type air-bearing stage (Liang et al. 2019, Fig. 1-2): a base, a beam
-- driven along x by two motors, a slider driven along y on the beam, the
-- bearing groups AB_bb_v1/v2, AB_bb_h (on a carrier joined to the beam by a
-- flexure), AB_bs_v and the opposed AB_bs_h; builds the compiled-model
-- description (MODEL.md §1-2, §4.2, §9).
local aerostatic = require "nanostage.templates.aerostatic"
local plane_mirror = require "nanostage.templates.plane_mirror"
local trajectory = require "nanostage.templates.trajectory"
local flatness = require "nanostage.templates.flatness"
local environment = require "nanostage.templates.environment"
local servo = require "nanostage.templates.servo"

local G = 9.80665

-- a rigid body's parameters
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
  base = body("800 kg", { "70.8 kg.m2", "100.2 kg.m2", "162.7 kg.m2" }, {
    mount = { "enum", values = { "clamped", "isolated" }, default = "clamped",
              doc = "clamped to the ground, or on its isolators" },
    com_z = { "length", default = "-125 mm", doc = "CoM height (the guide plane is z = 0)" },
    isolator = { "ref:isolator", default = "pneumatic_1p5hz", doc = "isolator product" },
    isolator_x = { "length", default = "500 mm", range = { 0 }, open = true, doc = "isolators at x = ±isolator_x" },
    isolator_y = { "length", default = "400 mm", range = { 0 }, open = true, doc = "isolators at y = ±isolator_y" },
    isolator_z = { "length", default = "-250 mm", doc = "height of the isolators' acting points" },
  }, "granite base"),
  beam = body("20 kg", { "1.09 kg.m2", "0.048 kg.m2", "1.09 kg.m2" }, {
    com_z = { "length", default = "60 mm", doc = "CoM height above the guide plane" },
    half_width = { "length", default = "60 mm", range = { 0 }, open = true,
                   doc = "half width in x: the y guide faces are at x = ±half_width" },
  }, "beam (moves in x)"),
  carrier = body("2 kg", { "1.5e-3 kg.m2", "7.7e-3 kg.m2", "7.1e-3 kg.m2" }, {
    y = { "length", default = "-450 mm", doc = "y of the carrier's CoM (the beam's -y end)" },
  }, "AB_bb_h carrier"),
  slider = body("12 kg", { "0.10 kg.m2", "0.10 kg.m2", "0.18 kg.m2" }, {
    com_z = { "length", default = "60 mm", doc = "CoM height above the guide plane" },
  }, "slider (moves in x and y)"),
  flexure = { "table", default = {}, doc = "flexure hinge between beam and carrier, at the carrier's CoM", fields = {
    stiffness = { "stiffness", n = 3, default = { "1e8 N/m", "1e8 N/m", "1e8 N/m" }, doc = "translational stiffness x, y, z" },
    rot_stiffness = { "rot_stiffness", n = 3, default = { "2e4 N.m/rad", "2e4 N.m/rad", "1e4 N.m/rad" },
                      doc = "rotational stiffness about x, y, z (z: the hinge)" },
    damping_ratio = { "dimensionless", default = 0.015, range = { 0, 1 },
                      doc = "structural damping ratio of each direction (on the carrier mass, the beam inertia)" },
  } },
  bb_v = { "table", default = {}, doc = "AB_bb_v1 + AB_bb_v2: beam on the base plane, magnet preload", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    preload = { "force", default = "100 N", range = { 0 }, doc = "magnet preload per pad at the design gap" },
    preload_error = { "force", default = "0 N", doc = "error of the magnet preload per pad" },
    magnet_gap = { "length", default = "1 mm", range = { 0 }, open = true, doc = "magnetic gap beyond the film" },
    pad_dx = { "length", default = "50 mm", doc = "pads of a group at x = ±pad_dx" },
    group_y = { "length", default = "350 mm", doc = "groups v1, v2 at y = ∓group_y" },
    dx = offset "Δx_bbv: group centre relative to the beam's CoM",
    dy = offset "Δy_bbv",
  } },
  bb_h = { "table", default = {}, doc = "AB_bb_h: six pads on the carrier against the x guide, magnet preload", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    preload = { "force", default = "120 N", range = { 0 }, doc = "magnet preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the magnet preload per pad" },
    magnet_gap = { "length", default = "1 mm", range = { 0 }, open = true, doc = "magnetic gap beyond the film" },
    pad_dx = { "length", default = "60 mm", doc = "pads at x = -pad_dx, 0, +pad_dx" },
    pad_dz = { "length", default = "25 mm", doc = "pads at z = ±pad_dz" },
    dx = offset "Δx_bbh: group (carrier) centre relative to the beam's CoM",
    dz = offset "Δz_bbh",
  } },
  bs_v = { "table", default = {}, doc = "AB_bs_v: slider on the base plane, vacuum preload", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    preload = { "force", default = "120 N", range = { 0 }, doc = "vacuum preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the vacuum preload per pad" },
    pad_dx = { "length", default = "100 mm", doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = "100 mm", doc = "pads at y = ±pad_dy" },
    dx = offset "Δx_bsv: group centre relative to the slider's CoM",
    dy = offset "Δy_bsv",
  } },
  bs_h = { "table", default = {}, doc = "AB_bs_h: opposed pads on the slider against the beam's y guide faces", fields = {
    bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" },
    gap = { "length", default = "8 um", range = { 0 }, open = true, doc = "design film thickness of each side" },
    gap_error = { "length", default = "0 um", doc = "error of the total clearance (initial film thickness)" },
    pad_dy = { "length", default = "60 mm", doc = "pads at y = ±pad_dy on each face" },
    dx = offset "Δx_bsh: group centre relative to the slider's CoM",
    dy = offset "Δy_bsh",
    dz = offset "Δz_bsh",
  } },
  drive = { "table", default = {}, doc = "motors and their acting points", fields = {
    x = { "table", default = {}, doc = "the two x motors on the beam", fields = {
      motor = { "ref:motor", default = "ironless_x", doc = "motor product" },
      y_half = { "length", default = "400 mm", range = { 0 }, open = true, doc = "motors at y = ±y_half" },
      dz = offset "Δz_Fx: acting points relative to the CoM of the x-moving group",
      stator = { "enum", values = { "ground", "base" }, default = "ground", doc = "reaction frame or base" },
    } },
    y = { "table", default = {}, doc = "the y motor on the slider", fields = {
      motor = { "ref:motor", default = "ironless_y", doc = "motor product" },
      dx = offset "Δx_Fy: acting point relative to the slider's CoM",
      dz = offset "Δz_Fy",
      stator = { "enum", values = { "beam", "ground", "base" }, default = "beam", doc = "where the reaction goes" },
    } },
  } },
  operating_point = { "table", default = {}, doc = "operating point O_t on the slider", fields = {
    dz = { "length", default = "70 mm", doc = "height above the slider's CoM" },
  } },
  flatness = { "table", default = {}, doc = "flatness errors of the motion planes (MODEL.md §4.4)", fields = {
    bs_xy = { "ref:flatness", default = "flat", doc = "e_f_bs_xy: the base's x-y plane (AB_bb_v, AB_bs_v)" },
    bs_x = { "ref:flatness", default = "flat", doc = "e_f_bs_x: the x guide on the base (AB_bb_h)" },
    bm_y = { "ref:flatness", default = "flat", doc = "e_f_bm_y: the y guide faces of the beam (AB_bs_h)" },
  } },
  environment = { "ref:environment", default = "quiet", doc = "floor vibration under the base (MODEL.md §4.3)" },
  metrology = { "table", default = {},
    doc = "the paper's 2 + 1 layout: interferometers on the base (the ground when clamped), long mirrors on the slider",
    fields = {
    x = { "table", default = {}, doc = "channel X: beam along +x onto a mirror on the slider's -x side", fields = {
      interferometer = { "ref:interferometer", default = "plane_mirror_1axis", doc = "one-axis product" },
      distance = { "length", default = "250 mm", range = { 0 }, open = true,
                   doc = "D_0: aperture to mirror at the nominal pose" },
      mirror_offset = { "length", default = "150 mm", range = { 0 }, open = true,
                        doc = "mirror surface at x = x_O - mirror_offset" },
      mirror_length = { "length", default = "300 mm", range = { 0 }, open = true, doc = "mirror length along y" },
      mirror_height = { "length", default = "30 mm", range = { 0 }, open = true, doc = "mirror height along z" },
      dy = offset "beam's y relative to the operating point (an Abbe offset for yaw)",
      dz = offset "beam height relative to the operating point (an Abbe offset for pitch)",
    } },
    y = { "table", default = {}, doc = "channels Y1 (+x side), Y2: beams along +y onto a mirror on the slider's -y side",
      fields = {
      interferometer = { "ref:interferometer", default = "plane_mirror_2axis", doc = "two-axis product" },
      beam_spacing = { "length", optional = true, range = { 0 }, open = true,
                       doc = "D_b (default: the product's beam spacing)" },
      distance = { "length", default = "650 mm", range = { 0 }, open = true,
                   doc = "D_0: aperture (beyond the beam's -y end) to mirror at the nominal pose" },
      mirror_offset = { "length", default = "150 mm", range = { 0 }, open = true,
                        doc = "mirror surface at y = y_O - mirror_offset" },
      mirror_length = { "length", default = "300 mm", range = { 0 }, open = true, doc = "mirror length along x" },
      mirror_height = { "length", default = "30 mm", range = { 0 }, open = true, doc = "mirror height along z" },
      dx = offset "x of the beams' midpoint relative to the operating point (an Abbe offset for yaw)",
      dz = offset "beam height relative to the operating point (an Abbe offset for roll)",
    } },
  } },
  pads = { "table", default = {}, doc = "options of every pad", fields = {
    direction = { "enum", values = { "nominal", "surface" }, default = "nominal",
                  doc = "force along the guide's nominal normal (the paper) or its current one" },
    model = { "enum", values = { "nonlinear", "constant" }, default = "nonlinear",
              doc = "bearing model, or its constant-stiffness equivalent at the rated gap" },
  } },
  trajectory = { "ref:trajectory", default = "scan_step_scan", doc = "the motion" },
  servo = { "ref:servo", optional = true,
            doc = "closed-loop control of x, y, θz (MODEL.md §4.5, docs/SERVO.md); absent: open loop" },
  servo_options = servo.options,
  solver = { "table", default = {}, doc = "integration settings", fields = {
    integrator = { "enum", values = { "bdf_dense", "bdf_klu", "adams", "erk" }, default = "adams",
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

-- builds the description from validated parameters p; ctx.load(kind, name)
-- returns a validated library component
local function build(p, ctx)
  local d = { bodies = {}, markers = {}, surfaces = {}, elements = {} }
  local r0 = { ground = { 0, 0, 0 } }

  local function add_body(name, b, pos, rides)
    d.bodies[#d.bodies + 1] = { name = name, mass = b.mass, inertia = b.inertia, r0 = pos, rides = rides }
    r0[name] = pos
  end
  -- a marker at world point w (nominal) on body `on`
  local function marker(name, on, w)
    local o = r0[on]
    d.markers[#d.markers + 1] = { name = name, body = on, p = { w[1] - o[1], w[2] - o[2], w[3] - o[3] } }
    return name
  end
  -- a guide surface at world point w, with the flatness spec `flat` over the
  -- region {u0, u1, v0, v1} (m, surface coordinates) the pads travel on
  local function surface(name, on, w, u, n, flat, region, seed_offset)
    local o = r0[on]
    local spec = ctx.load("flatness", flat)
    if seed_offset and spec.seed then spec.seed = spec.seed + seed_offset end
    d.surfaces[#d.surfaces + 1] = { name = name, body = on, o = { w[1] - o[1], w[2] - o[2], w[3] - o[3] }, u = u, n = n,
                                    map = flatness.describe(spec, region) }
    return name
  end
  local function element(e) d.elements[#d.elements + 1] = e end

  -- bodies at their nominal CoMs (the slider at y = 0, the beam at x = 0)
  local isolated = p.base.mount == "isolated"
  local base = isolated and "base" or "ground"
  local zb, zs = p.beam.com_z, p.slider.com_z
  if isolated then add_body("base", p.base, { 0, 0, p.base.com_z }, "") end
  add_body("beam", p.beam, { 0, 0, zb }, "x")
  local cy, cx, cz = p.carrier.y, p.bb_h.dx, zb + p.bb_h.dz
  add_body("carrier", p.carrier, { cx, cy, cz }, "x")
  local sx = -p.bs_h.dx -- the beam sits between the AB_bs_h faces
  add_body("slider", p.slider, { sx, 0, zs }, "xy")
  for _, b in ipairs(d.bodies) do
    element { kind = "gravity", name = "gravity_" .. b.name, body = b.name }
  end

  -- pads: the load model of a bearing, or its constant equivalent at hr
  local function pad_load(bearing, hr)
    local load = aerostatic.load(bearing)
    if p.pads.model == "constant" then load = aerostatic.equivalent(load, hr) end
    return load
  end
  local function pad(name, bearing, load, mk, sf, h0, preload)
    element { kind = "pad", name = name, marker = mk, surface = sf, load = load, h0 = h0, preload = preload,
              c = bearing.damping, hmin = bearing.h_min, direction = p.pads.direction }
  end
  local rated = {}

  -- AB_bb_v1/v2: beam (and carrier) weight over four magnet-preloaded pads
  do
    local g = p.bb_v
    local b = ctx.load("bearing", g.bearing)
    local W = (p.beam.mass + p.carrier.mass) * G / 4
    local h = aerostatic.rated_gap(aerostatic.load(b), W + g.preload, "AB_bb_v (" .. g.bearing .. ")")
    rated.bb_v = h
    local sf = surface("base_plane", base, { 0, 0, 0 }, { 1, 0, 0 }, { 0, 0, 1 }, p.flatness.bs_xy,
                       { -0.5, 0.5, -0.4, 0.4 })
    local load = pad_load(b, h)
    for gi, gy in ipairs { -g.group_y, g.group_y } do
      for pi, px in ipairs { -g.pad_dx, g.pad_dx } do
        local n = ("AB_bb_v%d_%d"):format(gi, pi)
        pad(n, b, load, marker(n, "beam", { g.dx + px, g.dy + gy, h }), sf, h,
            { kind = "magnet", P0 = g.preload + g.preload_error, gm = g.magnet_gap })
      end
    end
  end

  -- AB_bb_h: six magnet-preloaded pads on the carrier against the x guide
  do
    local g = p.bb_h
    local b = ctx.load("bearing", g.bearing)
    local h = aerostatic.rated_gap(aerostatic.load(b), g.preload, "AB_bb_h (" .. g.bearing .. ")")
    rated.bb_h = h
    local sf = surface("x_guide", base, { 0, cy - h, cz }, { 1, 0, 0 }, { 0, 1, 0 }, p.flatness.bs_x,
                       { -0.5, 0.5, -g.pad_dz - 0.02, g.pad_dz + 0.02 })
    local load, k = pad_load(b, h), 0
    for _, px in ipairs { -g.pad_dx, 0, g.pad_dx } do
      for _, pz in ipairs { -g.pad_dz, g.pad_dz } do
        k = k + 1
        local n = ("AB_bb_h_%d"):format(k)
        pad(n, b, load, marker(n, "carrier", { cx + px, cy, cz + pz }), sf, h,
            { kind = "magnet", P0 = g.preload + g.preload_error, gm = g.magnet_gap })
      end
    end
  end

  -- AB_bs_v: slider weight over four vacuum-preloaded pads
  do
    local g = p.bs_v
    local b = ctx.load("bearing", g.bearing)
    local W = p.slider.mass * G / 4
    local h = aerostatic.rated_gap(aerostatic.load(b), W + g.preload, "AB_bs_v (" .. g.bearing .. ")")
    rated.bs_v = h
    local load = pad_load(b, h)
    for i, px in ipairs { -g.pad_dx, g.pad_dx } do
      for j, py in ipairs { -g.pad_dy, g.pad_dy } do
        local n = ("AB_bs_v_%d"):format(2 * (i - 1) + j)
        pad(n, b, load, marker(n, "slider", { sx + g.dx + px, g.dy + py, h }), "base_plane", h,
            { kind = "constant", P0 = g.preload + g.preload_error })
      end
    end
  end

  -- AB_bs_h: opposed pairs on the beam's ±x faces; the clearance sets the gaps
  do
    local g = p.bs_h
    local b = ctx.load("bearing", g.bearing)
    rated.bs_h = g.gap
    local h = g.gap + g.gap_error / 2
    local hw, z = p.beam.half_width, zs + g.dz
    local load, k = pad_load(b, g.gap), 0
    for _, side in ipairs { 1, -1 } do
      local sf = surface(side > 0 and "y_guide_pos" or "y_guide_neg", "beam", { side * hw, 0, zb }, { 0, 1, 0 },
                         { side, 0, 0 }, p.flatness.bm_y, { -0.45, 0.45, -0.06, 0.06 }, side > 0 and 0 or 1)
      for _, py in ipairs { -g.pad_dy, g.pad_dy } do
        k = k + 1
        local n = ("AB_bs_h_%d"):format(k)
        pad(n, b, load, marker(n, "slider", { side * (hw + h), g.dy + py, z }), sf, h, { kind = "none" })
      end
    end
  end

  -- flexure hinge between the beam and the carrier, at the carrier's CoM
  do
    local f = p.flexure
    local K = { f.stiffness[1], f.stiffness[2], f.stiffness[3], f.rot_stiffness[1], f.rot_stiffness[2],
                f.rot_stiffness[3] }
    local M = { p.carrier.mass, p.carrier.mass, p.carrier.mass, p.beam.inertia[1], p.beam.inertia[2],
                p.beam.inertia[3] }
    local C = {}
    for i = 1, 6 do C[i] = 2 * f.damping_ratio * math.sqrt(K[i] * M[i]) end
    element { kind = "bushing", name = "flexure", marker_a = marker("flexure_carrier", "carrier", { cx, cy, cz }),
              marker_b = marker("flexure_beam", "beam", { cx, cy, cz }), K = K, C = C }
  end

  -- isolators: stiffness from each one's share of the mass; static wrenches
  -- balance the nominal pose (force and moment, minimum norm)
  if isolated then
    local iso = ctx.load("isolator", p.base.isolator)
    local mtot, cmx, cmy = 0, 0, 0
    for _, bd in ipairs(d.bodies) do
      mtot, cmx, cmy = mtot + bd.mass, cmx + bd.mass * bd.r0[1], cmy + bd.mass * bd.r0[2]
    end
    cmx, cmy = cmx / mtot, cmy / mtot
    local pts = {}
    for _, sxi in ipairs { -1, 1 } do
      for _, syi in ipairs { -1, 1 } do
        pts[#pts + 1] = { sxi * p.base.isolator_x, syi * p.base.isolator_y, p.base.isolator_z }
      end
    end
    -- rows: Σ F = m g, Σ F (y − y_c) = 0, Σ F (x − x_c) = 0; F = Aᵀ (A Aᵀ)⁻¹ b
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

  -- motors: two on the beam along x (lever rule about the x group's CoM), one
  -- on the slider along y
  do
    local mx, zx = 0, 0
    for _, n in ipairs { "beam", "carrier", "slider" } do
      for _, bd in ipairs(d.bodies) do
        if bd.name == n then mx, zx = mx + bd.mass, zx + bd.mass * bd.r0[3] end
      end
    end
    zx = zx / mx
    local x = p.drive.x
    local xs = x.stator == "base" and base or "ground"
    -- closed loop: each motor saturates at its product's peak force
    local lim_x, lim_y
    if p.servo then
      local sv = servo.merge(ctx.load("servo", p.servo), p.servo_options)
      d.servo = servo.describe(sv, { x = true, y = true, thz = true })
      if sv.force_limits then
        lim_x, lim_y = ctx.load("motor", x.motor).peak_force, ctx.load("motor", p.drive.y.motor).peak_force
      end
    end
    for i, y in ipairs { -x.y_half, x.y_half } do
      local n = ("motor_x%d"):format(i)
      element { kind = "actuator", name = n, marker = marker(n, "beam", { 0, y, zx + x.dz }), stator = xs,
                dir = { 1, 0, 0 }, axis = "x", limit = lim_x }
    end
    local y = p.drive.y
    local ys = y.stator == "base" and base or y.stator
    element { kind = "actuator", name = "motor_y", marker = marker("motor_y", "slider", { sx + y.dx, 0, zs + y.dz }),
              stator = ys, dir = { 0, 1, 0 }, axis = "y", limit = lim_y }
  end

  d.operating_point = marker("O_t", "slider", { sx, 0, zs + p.operating_point.dz })

  -- metrology (MODEL.md §3, §8): X on a one-axis, Y1/Y2 on a two-axis
  -- interferometer on the base, long mirrors on the slider; measured = the
  -- least-squares solver on (x, y, θz), which is eq. 17 for this layout
  do
    local mt, o = p.metrology, { sx, 0, zs + p.operating_point.dz }
    local place = { body = base, body_origin = r0[base], mirror_body = "slider", mirror_origin = r0.slider }
    local function ifm(name, g, beam, names, at, half, D_b)
      local spec = { name = name, names = names, beam = beam, distance = g.distance, at = at, mirror_half = half,
                     D_b = D_b }
      for k, v in pairs(place) do spec[k] = v end
      return plane_mirror.interferometer(ctx.load("interferometer", g.interferometer), spec)
    end
    local gx, gy = mt.x, mt.y
    local px = ctx.load("interferometer", gx.interferometer)
    local py = ctx.load("interferometer", gy.interferometer)
    if px.axes ~= 1 then error("metrology.x.interferometer: expected a one-axis product, got " .. px.axes .. " axes", 0) end
    if py.axes ~= 2 then error("metrology.y.interferometer: expected a two-axis product, got " .. py.axes .. " axes", 0) end
    local xm, ym = o[1] - gx.mirror_offset, o[2] - gy.mirror_offset
    d.sensors = {
      interferometers = {
        ifm("ifm_x", gx, "+x", { "X" }, { xm - gx.distance, o[2] + gx.dy, o[3] + gx.dz },
            { gx.mirror_length / 2, gx.mirror_height / 2 }),
        ifm("ifm_y", gy, "+y", { "Y1", "Y2" }, { o[1] + gy.dx, ym - gy.distance, o[3] + gy.dz },
            { gy.mirror_length / 2, gy.mirror_height / 2 }, gy.beam_spacing),
      },
      solver = { channels = { "X", "Y1", "Y2" }, dofs = { "x", "y", "thz" } },
    }
  end
  d.ground = environment.describe(ctx.load("environment", p.environment))
  d.metrology_body = base
  d.trajectory = trajectory.describe(ctx.load("trajectory", p.trajectory))
  d.settings = p.solver
  d.rated_gaps = rated
  return d
end

return {
  name = "htype",
  kind = "topology",
  doc = "H-type air-bearing stage: base, beam on x, slider on y, five bearing groups, three motors.",
  params = params,
  build = build,
}
