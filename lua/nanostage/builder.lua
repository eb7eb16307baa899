-- The description builder of the topology templates (docs/USER_TEMPLATES.md):
-- the schema fragments every topology shares, and a builder that assembles
-- the compiled-model description (docs/DUMP.md, docs/MODEL.md §1-2) with the
-- conventions of docs/DESIGN_NOTES.md. The bundled topologies use it; so can
-- a template of your own:
--
--   local B = require "nanostage.builder"
--   local d = B.new(ctx, p.pads)                  -- in build(p, ctx)
--   d:body("carriage", p.carriage, { 0, 0, zc }, "x")
--   d:gravity()
--   local v = d:pad_group("vertical", p.vertical, { preload = "vacuum", carries = p.carriage.mass, pads = 4 })
--   ...
--   return d:finish { operating_point = ..., trajectory = d:trajectory(p.trajectory), settings = p.solver }
--
-- Every position given to the builder is a world point of the nominal pose;
-- the builder stores markers and surfaces in their body's frame (each body's
-- frame at its CoM, axes parallel to W).
local components = require "nanostage.components"
local api = require "nanostage.api"

local B = {}

B.G = require("nanostage.core").g -- the kernel's standard gravity (NS_G_STANDARD)

-- the template of a component kind (nanostage.components), looked up when
-- used: the bundled one, or a user's template declaring the same kind
local function T(kind) return components.template(kind) end

-- ---- schema fragments ------------------------------------------------------

-- a rigid body's parameters (mass, principal inertia) and `extra` fields
function B.body(mass, inertia, extra, doc)
  api.arg("builder.body", 3, "extra", extra, "table", true)
  api.arg("builder.body", 4, "doc", doc, "string")
  local f = {
    mass = { "mass", default = mass, range = { 0 }, open = true, doc = "mass of the " .. doc },
    inertia = { "inertia", n = 3, default = inertia, doc = "principal inertia about the CoM (x, y, z) of the " .. doc },
  }
  for k, v in pairs(extra or {}) do f[k] = v end
  return { "table", default = {}, doc = doc, fields = f }
end

-- a length defaulting to zero: the offsets a study varies
function B.offset(doc) return { "length", default = "0 mm", doc = doc } end

-- the granite base: clamped, or on four isolators at (±x, ±y, z); d = the
-- defaults {mass, inertia, com_z, isolator_x, isolator_y, isolator_z}
function B.base(d)
  api.arg("builder.base", 1, "d", d, "table")
  return B.body(d.mass, d.inertia, {
    mount = { "enum", values = { "clamped", "isolated" }, default = "clamped",
              doc = "clamped to the ground, or on its isolators" },
    com_z = { "length", default = d.com_z, doc = "CoM height (the guide plane is z = 0)" },
    isolator = { "ref:isolator", default = "pneumatic_1p5hz", doc = "isolator product" },
    isolator_x = { "length", default = d.isolator_x, range = { 0 }, open = true, doc = "isolators at x = ±isolator_x" },
    isolator_y = { "length", default = d.isolator_y, range = { 0 }, open = true, doc = "isolators at y = ±isolator_y" },
    isolator_z = { "length", default = d.isolator_z, doc = "height of the isolators' acting points" },
  }, "granite base")
end

-- a pad group's parameters: the bearing product, the fields of its preload
-- kind (B.vacuum, B.magnet, B.opposed) and the template's own `fields`
function B.group(doc, preload, fields)
  api.arg("builder.group", 2, "preload", preload, "table")
  api.arg("builder.group", 3, "fields", fields, "table", true)
  local f = { bearing = { "ref:bearing", default = "orifice_40mm_5bar", doc = "bearing product" } }
  for k, v in pairs(preload) do f[k] = v end
  for k, v in pairs(fields or {}) do f[k] = v end
  return { "table", default = {}, doc = doc, fields = f }
end

-- vacuum preload (constant force) per pad, and its error
function B.vacuum(preload)
  return {
    preload = { "force", default = preload, range = { 0 }, doc = "vacuum preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the vacuum preload per pad" },
  }
end

-- magnet preload per pad (at the design gap), its error, the magnetic gap
function B.magnet(preload, doc)
  return {
    preload = { "force", default = preload, range = { 0 }, doc = doc or "magnet preload per pad" },
    preload_error = { "force", default = "0 N", doc = "error of the magnet preload per pad" },
    magnet_gap = { "length", default = "1 mm", range = { 0 }, open = true, doc = "magnetic gap beyond the film" },
  }
end

-- opposed pairs: the design film of each side and the clearance error
function B.opposed()
  return {
    gap = { "length", default = "8 um", range = { 0 }, open = true, doc = "design film thickness of each side" },
    gap_error = { "length", default = "0 um", doc = "error of the total clearance (initial film thickness)" },
  }
end

-- options of every pad (the `pads` argument of B.new)
function B.pad_options()
  return { "table", default = {}, doc = "options of every pad", fields = {
    direction = { "enum", values = { "nominal", "surface" }, default = "nominal",
                  doc = "force along the guide's nominal normal (the paper) or its current one" },
    model = { "enum", values = { "nonlinear", "constant" }, default = "nonlinear",
              doc = "bearing model, or its constant-stiffness equivalent at the rated gap" },
  } }
end

-- integration settings (the description's `settings`)
function B.solver()
  return { "table", default = {}, doc = "integration settings", fields = {
    integrator = { "enum", values = { "auto", "bdf", "bdf_dense", "bdf_klu", "adams", "erk", "erk8" }, default = "auto",
                   doc = "SUNDIALS integrator; auto: erk under a sampled servo, else adams; bdf: bdf_dense up to 12 states, "
                         .. "else bdf_klu (docs/TRAJECTORY_AND_METRICS.md)" },
    rtol = { "dimensionless", default = 1e-8, range = { 0, 1e-3 }, open = "lo",
             doc = "relative tolerance (above 1e-3 the errors are not resolved at all)" },
    atol_pos = { "length", default = "1e-13 m", range = { 0 }, open = true, doc = "absolute tolerance, positions" },
    atol_ang = { "angle", default = "1e-14 rad", range = { 0 }, open = true, doc = "absolute tolerance, angles" },
    atol_vel = { "velocity", default = "1e-10 m/s", range = { 0 }, open = true, doc = "absolute tolerance, velocities" },
    atol_omega = { "dimensionless", default = 1e-11, range = { 0 }, open = true,
                   doc = "absolute tolerance, angular velocities (rad/s)" },
    sample_rate = { "frequency", default = "10 kHz", range = { 0 }, open = true, doc = "output sample rate" },
    maps = { "enum", values = { "tabulated", "direct" }, default = "tabulated",
             doc = "spectral flatness maps under the pads: tabulated along the nominal path with a second-order expansion in the deviation (fast), or evaluated directly (exact, slower)" },
    jacobian = { "enum", values = { "differences", "analytic" }, optional = true,
                 doc = "BDF Jacobians: differences (the default), or the pads' and bushings' analytic ones" },
  } }
end

function B.trajectory(default, doc) return { "ref:trajectory", default = default, doc = doc or "the motion" } end
function B.environment(default, doc) return { "ref:environment", default = default, doc = doc } end

-- the optional servo reference, and its per-stage overrides (servo_options)
function B.servo(doc) return { "ref:servo", optional = true, doc = doc } end
function B.servo_options() return T("servo").options end

-- one interferometer of a metrology layout (d:metrology): its beam along a
-- world axis ("+x", "-x", "+y", "-y") onto a plane mirror on the moving body.
-- a = {interferometer = default product, distance, mirror_offset,
-- mirror_length, mirror_height (defaults), spacing = true to offer
-- beam_spacing (a multi-axis product's D_b), doc, and optional docs
-- distance_doc, cross_doc = {dx|dy = ..., dz = ...} for the beam's offsets
-- from the operating point across it}
function B.interferometer(beam, a)
  api.arg("builder.interferometer", 1, "beam", beam, "string")
  api.arg("builder.interferometer", 2, "a", a, "table")
  api.arg("builder.interferometer", 2, "a.cross_doc", a.cross_doc, "table", true)
  local ax = beam:sub(2, 2)
  local other = ax == "x" and "y" or "x"
  local sgn = beam:sub(1, 1) == "+" and "-" or "+"
  local f = {
    interferometer = { "ref:interferometer", default = a.interferometer, doc = a.product_doc or "interferometer product" },
    distance = { "length", default = a.distance, range = { 0 }, open = true,
                 doc = a.distance_doc or "D_0: aperture to mirror at the nominal pose" },
    mirror_offset = { "length", default = a.mirror_offset, range = { 0 }, open = true,
                      doc = ("mirror surface at %s = %s_O %s mirror_offset"):format(ax, ax, sgn) },
    mirror_length = { "length", default = a.mirror_length, range = { 0 }, open = true,
                      doc = "mirror length along " .. other },
    mirror_height = { "length", default = a.mirror_height, range = { 0 }, open = true, doc = "mirror height along z" },
  }
  local cross = a.cross_doc or {}
  f["d" .. other] = B.offset(cross["d" .. other]
                             or ("beam's %s relative to the operating point (an Abbe offset)"):format(other))
  f.dz = B.offset(cross.dz or "beam height relative to the operating point (an Abbe offset)")
  if a.spacing then
    f.beam_spacing = { "length", optional = true, range = { 0 }, open = true,
                       doc = "D_b (default: the product's beam spacing)" }
  end
  return { "table", default = {}, doc = a.doc, fields = f }
end

-- a metrology layout's parameters: `fields` the interferometers
-- (B.interferometer), keyed as d:metrology's spec.interferometers
function B.metrology(doc, fields) return { "table", default = {}, doc = doc, fields = fields } end

-- the 2 + 1 layout of the paper: channel X on a one-axis product, Y1/Y2 on a
-- two-axis one, interferometers on the base, long mirrors on `carrier` (its
-- name in the docs); the y apertures `y_distance` from their mirror, `beyond`
-- saying where that puts them
function B.metrology_2p1(doc, carrier, y_distance, beyond)
  return B.metrology(doc, {
    x = B.interferometer("+x", {
      doc = ("channel X: beam along +x onto a mirror on the %s's -x side"):format(carrier),
      interferometer = "plane_mirror_1axis", product_doc = "one-axis product", distance = "250 mm",
      mirror_offset = "150 mm", mirror_length = "300 mm", mirror_height = "30 mm",
      cross_doc = { dy = "beam's y relative to the operating point (an Abbe offset for yaw)",
                    dz = "beam height relative to the operating point (an Abbe offset for pitch)" } }),
    y = B.interferometer("+y", {
      doc = ("channels Y1 (+x side), Y2: beams along +y onto a mirror on the %s's -y side"):format(carrier),
      interferometer = "plane_mirror_2axis", product_doc = "two-axis product", spacing = true,
      distance = y_distance, mirror_offset = "150 mm", mirror_length = "300 mm", mirror_height = "30 mm",
      distance_doc = ("D_0: aperture (%s) to mirror at the nominal pose"):format(beyond),
      cross_doc = { dx = "x of the beams' midpoint relative to the operating point (an Abbe offset for yaw)",
                    dz = "beam height relative to the operating point (an Abbe offset for roll)" } }),
  })
end

-- ---- the description builder ----------------------------------------------

local D = {}
D.__index = D

-- B.new(ctx, pads) -> a builder; ctx the build context, pads the validated
-- B.pad_options() (nil: nonlinear pads, the kernel's default direction)
function B.new(ctx, pads)
  api.arg("builder.new", 2, "pads", pads, "table", true)
  return setmetatable({
    ctx = ctx,
    pads = pads or {},
    desc = { bodies = {}, markers = {}, surfaces = {}, elements = {} },
    r0 = { ground = { 0, 0, 0 } }, -- nominal CoM of each body
    base_name = "ground",
    rated = {},                    -- rated gap of each pad group
    products = {},                 -- actuator element -> motor product name
  }, D)
end

-- a body at its nominal CoM `pos` (world); `rides` the axes it moves on ("",
-- "x", "y", "xy")
function D:body(name, b, pos, rides)
  local list = self.desc.bodies
  list[#list + 1] = { name = name, mass = b.mass, inertia = b.inertia, r0 = pos, rides = rides }
  self.r0[name] = pos
  return name
end

-- the base: a body at (0, 0, com_z) when p.mount is "isolated", else the
-- ground; returns the name of what the guides are fixed to
function D:base(p)
  self.base_params = p
  if p.mount == "isolated" then
    self:body("base", p, { 0, 0, p.com_z }, "")
    self.base_name = "base"
  end
  return self.base_name
end

-- the nominal CoM (world) of a body
function D:origin(name) return self.r0[name] end

-- total mass and centre of mass {x, y, z} of the named bodies (all of them
-- without names), at the nominal pose
function D:centre_of_mass(names)
  local bodies = self.desc.bodies
  if names then
    bodies = {}
    for _, n in ipairs(names) do
      for _, bd in ipairs(self.desc.bodies) do
        if bd.name == n then bodies[#bodies + 1] = bd end
      end
    end
  end
  local m, cx, cy, cz = 0, 0, 0, 0
  for _, bd in ipairs(bodies) do
    m, cx, cy, cz = m + bd.mass, cx + bd.mass * bd.r0[1], cy + bd.mass * bd.r0[2], cz + bd.mass * bd.r0[3]
  end
  return m, { cx / m, cy / m, cz / m }
end

function D:element(e)
  local list = self.desc.elements
  list[#list + 1] = e
  return e
end

-- gravity on every body added so far (one element per body)
function D:gravity()
  for _, b in ipairs(self.desc.bodies) do
    self:element { kind = "gravity", name = "gravity_" .. b.name, body = b.name }
  end
end

-- a marker at world point w on body `on`; returns its name
function D:marker(name, on, w)
  local o = self.r0[on]
  local list = self.desc.markers
  list[#list + 1] = { name = name, body = on, p = { w[1] - o[1], w[2] - o[2], w[3] - o[3] } }
  return name
end

-- a guide surface of body `on` through world point w, tangent u, normal n;
-- flat (optional) = {spec = flatness product, region = {u0, u1, v0, v1} (m,
-- surface coordinates the pads travel on), seed_offset = added to its seed}
function D:surface(name, on, w, u, n, flat)
  local o = self.r0[on]
  local s = { name = name, body = on, o = { w[1] - o[1], w[2] - o[2], w[3] - o[3] }, u = u, n = n }
  if flat then
    local spec = self.ctx.load("flatness", flat.spec)
    if flat.seed_offset and spec.seed then spec.seed = spec.seed + flat.seed_offset end
    s.map = T("flatness").describe(spec, flat.region)
  end
  local list = self.desc.surfaces
  list[#list + 1] = s
  return name
end

-- ---- pad groups --------------------------------------------------------------

local G_ = {}
G_.__index = G_

-- d:pad_group(tag, g, spec) -> a group of pads of one bearing product
-- g.bearing; spec.preload is
--   "vacuum" or "magnet": the pads carry spec.carries (kg) over spec.pads
--     pads (none: only the preload) plus the preload g.preload; the group's
--     design gap is the rated gap where f_air(h) = that load
--     (g.preload_error, g.magnet_gap: the error and the magnet's gap);
--   "opposed": opposed pairs with the design film g.gap on each side; a
--     clearance error g.gap_error adds half of itself to each side.
-- The group has `h` (each pad's initial gap: put its marker there), `rated`
-- (the design gap, in the description's rated_gaps[tag]), `bearing` and
-- `load` (the kernel load, the constant equivalent at `rated` when
-- pads.model = "constant"). spec.who names the group in errors (default tag).
function D:pad_group(tag, g, spec)
  local A = T("bearing")
  local b = self.ctx.load("bearing", g.bearing)
  local grp = setmetatable({ builder = self, bearing = b, kind = spec.preload, g = g }, G_)
  if spec.preload == "opposed" then
    grp.rated = A.check_gap(b, g.gap, ("%s (%s)"):format(spec.who or tag, g.bearing))
    grp.h = g.gap + g.gap_error / 2
  else
    local F = g.preload
    if spec.carries then F = spec.carries * B.G / spec.pads + g.preload end
    local who = ("%s (%s)"):format(spec.who or tag, g.bearing)
    grp.rated = A.check_gap(b, A.rated_gap(A.load(b), F, who), who)
    grp.h = grp.rated
  end
  self.rated[tag] = grp.rated
  grp.load = A.load(b)
  if self.pads.model == "constant" then grp.load = A.equivalent(grp.load, grp.rated) end
  return grp
end

-- the preload description of one pad
function G_:preload()
  local g = self.g
  if self.kind == "magnet" then
    return { kind = "magnet", P0 = g.preload + (g.preload_error or 0), gm = g.magnet_gap }
  elseif self.kind == "vacuum" then
    return { kind = "constant", P0 = g.preload + (g.preload_error or 0) }
  end
  return { kind = "none" }
end

-- a pad of the group on body `on`, its marker at world point w, against
-- `surface`
function G_:pad(name, on, w, surface)
  local d, b = self.builder, self.bearing
  return d:element { kind = "pad", name = name, marker = d:marker(name, on, w), surface = surface, load = self.load,
                     h0 = self.h, preload = self:preload(), c = b.damping, hmin = b.h_min,
                     direction = d.pads.direction }
end

-- four pads of body `on` at the corners (x[i], y[j], z) against `surface`,
-- named name:format(k), k = 1..4 (x outer)
function G_:corners(name, on, surface, x, y, z)
  local k = 0
  for _, px in ipairs(x) do
    for _, py in ipairs(y) do
      k = k + 1
      self:pad(name:format(k), on, { px, py, z }, surface)
    end
  end
end

-- opposed pairs of body `on` straddling a rail of body r.guide: its faces at
-- world coordinate r.across (1: faces ±x, a rail along y; 2: faces ±y, a rail
-- along x) = ±r.half_width, surfaces r.surface .. "_pos" / "_neg" through
-- height r.face_z (default r.z), with flatness r.flatness (optional: the
-- flatness product, r.region; the _neg face's seed + 1); on each face (+
-- first) pads at the positions r.along, height r.z, named r.pads:format(k)
function G_:rail(on, r)
  local d, hw, h, a = self.builder, r.half_width, self.h, r.across
  local k = 0
  for _, s in ipairs { 1, -1 } do
    local o, n = { 0, 0, r.face_z or r.z }, { 0, 0, 0 }
    o[a], n[a] = s * hw, s
    local flat = r.flatness and { spec = r.flatness, region = r.region, seed_offset = s > 0 and 0 or 1 }
    local sf = d:surface(r.surface .. (s > 0 and "_pos" or "_neg"), r.guide, o, a == 2 and { 1, 0, 0 } or { 0, 1, 0 },
                         n, flat)
    for _, at in ipairs(r.along) do
      k = k + 1
      local w = { 0, 0, r.z }
      w[a], w[3 - a] = s * (hw + h), at
      self:pad(r.pads:format(k), on, w, sf)
    end
  end
end

-- ---- mounts, motors, control -------------------------------------------------

-- the base's isolators, when d:base made it a body: four at (±isolator_x,
-- ±isolator_y, isolator_z), stiffness from each one's share of the total mass
-- and the product's frequencies, static forces the minimum-norm vertical
-- forces balancing force and moment of the nominal pose
function D:isolators()
  local p = self.base_params
  if self.base_name ~= "base" then return end
  local iso = self.ctx.load("isolator", p.isolator)
  local mtot, cm = self:centre_of_mass()
  local cmx, cmy = cm[1], cm[2]
  local pts = {}
  for _, sx in ipairs { -1, 1 } do
    for _, sy in ipairs { -1, 1 } do
      pts[#pts + 1] = { sx * p.isolator_x, sy * p.isolator_y, p.isolator_z }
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
  local lam = self.ctx.solve3(N, { mtot * B.G, 0, 0 })
  local share = mtot / #pts
  local kz = share * (2 * math.pi * iso.frequency_z) ^ 2
  local kxy = share * (2 * math.pi * iso.frequency_xy) ^ 2
  local function c(k) return 2 * iso.damping_ratio * math.sqrt(k * share) end
  for i, q in ipairs(pts) do
    local F = lam[1] * A[1][i] + lam[2] * A[2][i] + lam[3] * A[3][i]
    local n = ("isolator_%d"):format(i)
    self:element { kind = "bushing", name = n, marker_a = self:marker(n .. "_base", "base", q),
                   marker_b = self:marker(n .. "_ground", "ground", q), K = { kxy, kxy, kz, 0, 0, 0 },
                   C = { c(kxy), c(kxy), c(kz), 0, 0, 0 }, W0 = { 0, 0, F, 0, 0, 0 } }
  end
end

local function direction(axis)
  if axis == "x" then return { 1, 0, 0 } elseif axis == "y" then return { 0, 1, 0 } end
end

-- a motor: m.name, on body m.on, acting at world point m.at along its axis
-- m.axis ("x", "y"; m.dir to override the direction), reacting on m.stator
-- ("base": the base, i.e. the ground when clamped); m.motor the product
-- (optional: loaded here, and its peak force the limit under a servo with
-- force limits)
function D:motor(m)
  if m.motor then self.ctx.load("motor", m.motor) end
  local stator = m.stator == "base" and self.base_name or m.stator
  local e = self:element { kind = "actuator", name = m.name, marker = self:marker(m.name, m.on, m.at),
                           stator = stator, dir = m.dir or direction(m.axis), axis = m.axis }
  self.products[e] = m.motor
  return e
end

-- closed loop (after the motors): the library servo `name` merged with the
-- stage's `options`, on the axes `available` ({x = true, ...}: those the stage
-- has motors for); `measured` (optional) replaces the servo's feedback unless
-- the options set it. Force limits: each motor at its product's peak force.
-- Nothing without a servo (open loop).
function D:servo(name, options, available, measured)
  if not name then return end
  local servo = T("servo")
  local sv = servo.merge(self.ctx.load("servo", name), options)
  if measured and not (options and options.measured) then sv.measured = measured end
  self.desc.servo = servo.describe(sv, available)
  if sv.force_limits then
    for _, e in ipairs(self.desc.elements) do
      if self.products[e] then e.limit = self.ctx.load("motor", self.products[e]).peak_force end
    end
  end
  return sv
end

-- the description of trajectory `name`; `only` (optional) = {axis = true,
-- ...} the axes its moves may use, `why` the reason given when one does not
function D:trajectory(name, only, why)
  local tr = self.ctx.load("trajectory", name)
  if only then
    for i, s in ipairs(tr.segments) do
      if s.kind == "move" and not only[s.axis] then
        error(("trajectory '%s' segment %d moves %s: %s"):format(name, i, s.axis, why), 0)
      end
    end
  end
  return T("trajectory").describe(tr)
end

-- the description of the floor vibration `name` (the description's `ground`)
function D:environment(name) return T("environment").describe(self.ctx.load("environment", name)) end

-- ---- metrology ---------------------------------------------------------------

local AXES_WORDS = { "one-axis", "two-axis", "three-axis" }

-- the description's `sensors` (docs/MODEL.md §3, §8, docs/INTERFEROMETERS.md):
-- interferometers on spec.body (default the base: the ground when clamped),
-- mirrors on spec.mirror_body; every beam through the operating point's world
-- position spec.op offset by its group's dx/dy, dz. m = the validated
-- B.metrology parameters; spec.interferometers = a list of {key (the field
-- of m), name (the interferometer's), beam ("+x", ...), channels (names, one
-- per axis of the product)}; spec.solver = {channels, dofs} (default: every
-- channel; dofs required). Each product must have as many axes as its
-- channels (error "metrology.<key>.interferometer: expected a one-axis
-- product, got N axes"). The mirror's surface is mirror_offset before O
-- along the beam, the aperture `distance` before the mirror.
function D:metrology(m, spec)
  local body = spec.body or self.base_name
  local o = spec.op
  local products = {}
  for i, s in ipairs(spec.interferometers) do
    local pr = self.ctx.load("interferometer", m[s.key].interferometer)
    if pr.axes ~= #s.channels then
      error(("metrology.%s.interferometer: expected a %s product, got %d axes"):format(s.key,
        AXES_WORDS[#s.channels] or (#s.channels .. "-axis"), pr.axes), 0)
    end
    products[i] = pr
  end
  local ifms, all = {}, {}
  for i, s in ipairs(spec.interferometers) do
    local g = m[s.key]
    local a = s.beam:sub(2, 2) == "x" and 1 or 2
    local sg = s.beam:sub(1, 1) == "+" and 1 or -1
    local at = { o[1] + (g.dx or 0), o[2] + (g.dy or 0), o[3] + g.dz }
    if sg > 0 then
      at[a] = o[a] - g.mirror_offset - g.distance
    else
      at[a] = o[a] + g.mirror_offset + g.distance
    end
    ifms[i] = T("interferometer").interferometer(products[i], {
      name = s.name, names = s.channels, beam = s.beam, distance = g.distance, at = at,
      mirror_half = { g.mirror_length / 2, g.mirror_height / 2 }, D_b = g.beam_spacing,
      body = body, body_origin = self:origin(body), mirror_body = spec.mirror_body,
      mirror_origin = self:origin(spec.mirror_body) })
    for _, c in ipairs(s.channels) do all[#all + 1] = c end
  end
  local sv = spec.solver or {}
  return { interferometers = ifms, solver = { channels = sv.channels or all, dofs = sv.dofs } }
end

-- the description: `fields` (operating_point, metrology_body, trajectory,
-- settings, sensors, ground, ...) added to the bodies, markers, surfaces and
-- elements, and the rated gaps of the pad groups
function D:finish(fields)
  local d = self.desc
  for k, v in pairs(fields or {}) do d[k] = v end
  if next(self.rated) then d.rated_gaps = self.rated end
  return d
end

return B
