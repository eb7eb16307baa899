-- H-type air-bearing stage (Liang et al. 2019, Fig. 1-2): a base, a beam
-- driven along x by two motors, a slider driven along y on the beam, the
-- bearing groups AB_bb_v1/v2, AB_bb_h (on a carrier joined to the beam by a
-- flexure), AB_bs_v and the opposed AB_bs_h; builds the compiled-model
-- description (docs/MODEL.md §1-2, §4.2, §9) through nanostage.builder.
local B = require "nanostage.builder"

local body, offset = B.body, B.offset

local params = {
  base = B.base { mass = "800 kg", inertia = { "70.8 kg.m2", "100.2 kg.m2", "162.7 kg.m2" }, com_z = "-125 mm",
                  isolator_x = "500 mm", isolator_y = "400 mm", isolator_z = "-250 mm" },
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
  bb_v = B.group("AB_bb_v1 + AB_bb_v2: beam on the base plane, magnet preload",
                 B.magnet("100 N", "magnet preload per pad at the design gap"), {
    pad_dx = { "length", default = "50 mm", doc = "pads of a group at x = ±pad_dx" },
    group_y = { "length", default = "350 mm", doc = "groups v1, v2 at y = ∓group_y" },
    dx = offset "Δx_bbv: group centre relative to the beam's CoM",
    dy = offset "Δy_bbv",
  }),
  bb_h = B.group("AB_bb_h: six pads on the carrier against the x guide, magnet preload", B.magnet "120 N", {
    pad_dx = { "length", default = "60 mm", doc = "pads at x = -pad_dx, 0, +pad_dx" },
    pad_dz = { "length", default = "25 mm", doc = "pads at z = ±pad_dz" },
    dx = offset "Δx_bbh: group (carrier) centre relative to the beam's CoM",
    dz = offset "Δz_bbh",
  }),
  bs_v = B.group("AB_bs_v: slider on the base plane, vacuum preload", B.vacuum "120 N", {
    pad_dx = { "length", default = "100 mm", doc = "pads at x = ±pad_dx" },
    pad_dy = { "length", default = "100 mm", doc = "pads at y = ±pad_dy" },
    dx = offset "Δx_bsv: group centre relative to the slider's CoM",
    dy = offset "Δy_bsv",
  }),
  bs_h = B.group("AB_bs_h: opposed pads on the slider against the beam's y guide faces", B.opposed(), {
    pad_dy = { "length", default = "60 mm", doc = "pads at y = ±pad_dy on each face" },
    dx = offset "Δx_bsh: group centre relative to the slider's CoM",
    dy = offset "Δy_bsh",
    dz = offset "Δz_bsh",
  }),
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
  flatness = { "table", default = {}, doc = "flatness errors of the motion planes (docs/MODEL.md §4.4)", fields = {
    bs_xy = { "ref:flatness", default = "flat", doc = "e_f_bs_xy: the base's x-y plane (AB_bb_v, AB_bs_v)" },
    bs_x = { "ref:flatness", default = "flat", doc = "e_f_bs_x: the x guide on the base (AB_bb_h)" },
    bm_y = { "ref:flatness", default = "flat", doc = "e_f_bm_y: the y guide faces of the beam (AB_bs_h)" },
  } },
  environment = B.environment("quiet", "floor vibration under the base (docs/MODEL.md §4.3)"),
  metrology = B.metrology_2p1(
    "the paper's 2 + 1 layout: interferometers on the base (the ground when clamped), long mirrors on the slider",
    "slider", "650 mm", "beyond the beam's -y end"),
  pads = B.pad_options(),
  trajectory = B.trajectory "scan_step_scan",
  servo = B.servo "closed-loop control of x, y, θz (docs/MODEL.md §4.5, docs/SERVO.md); absent: open loop",
  servo_options = B.servo_options(),
  solver = B.solver(),
}

-- builds the description from validated parameters p; ctx.load(kind, name)
-- returns a validated library component
local function build(p, ctx)
  local d = B.new(ctx, p.pads)

  -- bodies at their nominal CoMs (the slider at y = 0, the beam at x = 0)
  local base = d:base(p.base)
  local zb, zs = p.beam.com_z, p.slider.com_z
  d:body("beam", p.beam, { 0, 0, zb }, "x")
  local cy, cx, cz = p.carrier.y, p.bb_h.dx, zb + p.bb_h.dz
  d:body("carrier", p.carrier, { cx, cy, cz }, "x")
  local sx = -p.bs_h.dx -- the beam sits between the AB_bs_h faces
  d:body("slider", p.slider, { sx, 0, zs }, "xy")
  d:gravity()

  -- AB_bb_v1/v2: beam (and carrier) weight over four magnet-preloaded pads
  local g = p.bb_v
  local bb_v = d:pad_group("bb_v", g, { preload = "magnet", carries = p.beam.mass + p.carrier.mass, pads = 4,
                                        who = "AB_bb_v" })
  local plane = d:surface("base_plane", base, { 0, 0, 0 }, { 1, 0, 0 }, { 0, 0, 1 },
                          { spec = p.flatness.bs_xy, region = { -0.5, 0.5, -0.4, 0.4 } })
  for gi, gy in ipairs { -g.group_y, g.group_y } do
    for pi, px in ipairs { -g.pad_dx, g.pad_dx } do
      bb_v:pad(("AB_bb_v%d_%d"):format(gi, pi), "beam", { g.dx + px, g.dy + gy, bb_v.h }, plane)
    end
  end

  -- AB_bb_h: six magnet-preloaded pads on the carrier against the x guide
  g = p.bb_h
  local bb_h = d:pad_group("bb_h", g, { preload = "magnet", who = "AB_bb_h" })
  local guide = d:surface("x_guide", base, { 0, cy - bb_h.h, cz }, { 1, 0, 0 }, { 0, 1, 0 },
                          { spec = p.flatness.bs_x, region = { -0.5, 0.5, -g.pad_dz - 0.02, g.pad_dz + 0.02 } })
  local k = 0
  for _, px in ipairs { -g.pad_dx, 0, g.pad_dx } do
    for _, pz in ipairs { -g.pad_dz, g.pad_dz } do
      k = k + 1
      bb_h:pad(("AB_bb_h_%d"):format(k), "carrier", { cx + px, cy, cz + pz }, guide)
    end
  end

  -- AB_bs_v: slider weight over four vacuum-preloaded pads
  g = p.bs_v
  local bs_v = d:pad_group("bs_v", g, { preload = "vacuum", carries = p.slider.mass, pads = 4, who = "AB_bs_v" })
  bs_v:corners("AB_bs_v_%d", "slider", plane, { sx + g.dx - g.pad_dx, sx + g.dx + g.pad_dx },
               { g.dy - g.pad_dy, g.dy + g.pad_dy }, bs_v.h)

  -- AB_bs_h: opposed pairs on the beam's ±x faces; the clearance sets the gaps
  g = p.bs_h
  d:pad_group("bs_h", g, { preload = "opposed" }):rail("slider", {
    guide = "beam", across = 1, half_width = p.beam.half_width, z = zs + g.dz, face_z = zb,
    along = { g.dy - g.pad_dy, g.dy + g.pad_dy }, surface = "y_guide", pads = "AB_bs_h_%d",
    flatness = p.flatness.bm_y, region = { -0.45, 0.45, -0.06, 0.06 } })

  -- flexure hinge between the beam and the carrier, at the carrier's CoM;
  -- damping on the carrier's mass (translations), the beam's inertia (rotations)
  do
    local f = p.flexure
    local K = { f.stiffness[1], f.stiffness[2], f.stiffness[3], f.rot_stiffness[1], f.rot_stiffness[2],
                f.rot_stiffness[3] }
    local M = { p.carrier.mass, p.carrier.mass, p.carrier.mass, p.beam.inertia[1], p.beam.inertia[2],
                p.beam.inertia[3] }
    local C = {}
    for i = 1, 6 do C[i] = 2 * f.damping_ratio * math.sqrt(K[i] * M[i]) end
    d:element { kind = "bushing", name = "flexure", marker_a = d:marker("flexure_carrier", "carrier", { cx, cy, cz }),
                marker_b = d:marker("flexure_beam", "beam", { cx, cy, cz }), K = K, C = C }
  end

  d:isolators()

  -- motors: two on the beam along x (lever rule about the x group's CoM), one
  -- on the slider along y; closed loop on x, y, θz
  local _, cg = d:centre_of_mass { "beam", "carrier", "slider" }
  local x, y = p.drive.x, p.drive.y
  for i, my in ipairs { -x.y_half, x.y_half } do
    d:motor { name = ("motor_x%d"):format(i), on = "beam", at = { 0, my, cg[3] + x.dz }, axis = "x",
              stator = x.stator, motor = x.motor }
  end
  d:motor { name = "motor_y", on = "slider", at = { sx + y.dx, 0, zs + y.dz }, axis = "y", stator = y.stator,
            motor = y.motor }
  d:servo(p.servo, p.servo_options, { x = true, y = true, thz = true })

  local o = { sx, 0, zs + p.operating_point.dz }
  local op = d:marker("O_t", "slider", o)

  -- metrology (docs/MODEL.md §3, §8): X on a one-axis, Y1/Y2 on a two-axis
  -- interferometer on the base, long mirrors on the slider; measured = the
  -- least-squares solver on (x, y, θz), which is eq. 17 for this layout
  local sensors = d:metrology(p.metrology, {
    op = o, mirror_body = "slider",
    interferometers = { { key = "x", name = "ifm_x", beam = "+x", channels = { "X" } },
                        { key = "y", name = "ifm_y", beam = "+y", channels = { "Y1", "Y2" } } },
    solver = { dofs = { "x", "y", "thz" } },
  })

  return d:finish {
    operating_point = op,
    sensors = sensors,
    ground = d:environment(p.environment),
    metrology_body = base,
    trajectory = d:trajectory(p.trajectory),
    settings = p.solver,
  }
end

return {
  name = "htype",
  kind = "topology",
  doc = "H-type air-bearing stage: base, beam on x, slider on y, five bearing groups, three motors.",
  params = params,
  build = build,
}
