-- Tests of the linear analysis from Lua (model:modes, model:frf,
-- nanostage.modes): the H-type reference's rigid-body modes and participation,
-- a free decay of the H-type at its modal frequencies, the static compliance
-- of a bushing-restrained body, and the `nanostage modes` entry point.
local ns = require "nanostage"
local core = require "nanostage.core"
local modes = require "nanostage.modes"

local check = require "check"
local tmp = check.tmpdir "test_modes"
ns.add_path "fixtures/user_lib" -- the 50 ms dwell of the free decay

-- ---- the H-type reference ---------------------------------------------------
-- Reference: the x group (beam, carrier, slider) and the slider along y have
-- no stiffness open loop (air bearings carry nothing along a motion axis), so
-- exactly two rigid-body modes, along x and y; every other mode is elastic.
local htype = ns.stage "htype_reference"
local model = htype:compile()
local md, info = model:modes()
check.ok(#md == 18 and info.nrigid == 2, "H-type: 18 modes, 2 rigid")
check.ok(md[1].kind == "rigid" and md[1].axis == "x", "H-type: mode 1 is the x axis")
check.ok(md[2].kind == "rigid" and md[2].axis == "y", "H-type: mode 2 is the y axis")
-- the x rigid mode moves the x group together, the y mode the slider alone
check.near(md[1].shape.beam.x, md[1].shape.slider.x, 1e-6, "x rigid mode: beam and slider move together")
check.near(md[1].shape.carrier.x, md[1].shape.slider.x, 1e-6, "x rigid mode: carrier with them")
check.near(md[2].participation.slider.y, 1, 1e-6, "y rigid mode: the slider along y")
check.near(md[1].participation.beam.x, 20 / 34, 1e-6, "x rigid mode: the beam's share of the kinetic energy is m_beam/m_X")
for i = 3, #md do
  local m = md[i]
  check.ok(m.kind == "elastic" and m.frequency_hz > 1, ("H-type mode %d elastic"):format(i))
  check.ok(m.mac > 0.99, ("H-type mode %d: damped and undamped shapes match (MAC %.4f)"):format(i, m.mac))
  check.ok(m.damping_ratio > 0 and m.damping_ratio < 0.5, ("H-type mode %d: damping ratio"):format(i))
  local sum = 0
  for _, p in pairs(m.participation) do sum = sum + p.total end
  check.near(sum, 1, 1e-9, ("H-type mode %d: kinetic-energy fractions sum to 1"):format(i))
  check.ok(md[i].undamped_hz >= md[i - 1].undamped_hz, "elastic modes sorted by frequency")
end
check.ok(info.asymmetry < 1e-3, "H-type: K nearly symmetric")
print("H-type reference, first 12 modes (open loop):")
print(modes.table(md, 12))

-- ---- a free decay of the H-type -------------------------------------------
-- Reference: the equilibrium displaced by 1 nm along an undamped mode shape
-- oscillates at that mode's damped frequency |Im λ|/2π; the period from the
-- zero crossings of the modal coordinate φᵀM(q − q0), within 0.5 %.
do
  local s = htype:copy()
  s:set("trajectory", "user_dwell_50ms")
  s:set("solver.sample_rate", "200 kHz")
  s:set("solver.integrator", "erk")
  local mdl = s:compile()
  local lin = mdl:linearize()
  local eq = mdl:equilibrium()
  local nq = lin.nq
  local function state_index(j) return 12 * ((j - 1) // 6) + (j - 1) % 6 + 1 end
  for _, pick in ipairs { 6, 10, 13 } do -- beam y, slider z, slider x (lightly damped)
    local phi = md[pick].vector
    local x0 = {}
    for k, v in ipairs(eq.x) do x0[k] = v end
    for j = 1, nq do x0[state_index(j)] = x0[state_index(j)] + 1e-9 * phi[j] end
    local run = mdl:simulate(x0, nil, { state = true })
    assert(run:ok())
    local Mphi = {}
    for i = 1, nq do
      local sacc = 0
      for j = 1, nq do sacc = sacc + lin.M[i][j] * phi[j] end
      Mphi[i] = sacc
    end
    local t = run:column "t"
    local prev, first, last, n = nil, nil, nil, 0
    for k = 1, #t do
      local x = run:state(k)
      local y = 0
      for j = 1, nq do y = y + Mphi[j] * (x[state_index(j)] - eq.x[state_index(j)]) end
      if prev and (prev > 0) ~= (y > 0) then
        local tc = t[k - 1] + (t[k] - t[k - 1]) * prev / (prev - y)
        first = first or tc
        last, n = tc, n + 1
      end
      prev = y
    end
    local f = 0.5 * (n - 1) / (last - first)
    check.near(f, md[pick].frequency_hz, 5e-3 * md[pick].frequency_hz, ("free decay of H-type mode %d"):format(pick))
    print(("free decay of H-type mode %d (%s): %.3f Hz simulated, %.3f Hz modal (%.1e relative)"):format(pick,
      md[pick].label, f, md[pick].frequency_hz, math.abs(f / md[pick].frequency_hz - 1)))
  end
end

-- ---- frequency responses ----------------------------------------------------
-- a body on a 6-DOF bushing with a constant-force actuator at an offset point
local function bushing_model(F)
  return core.model {
    bodies = { { name = "body", mass = 5, inertia = { 0.2, 0.3, 0.4 }, r0 = { 0.05, -0.02, 0.1 } } },
    markers = { { name = "PA", body = "body", p = { -0.05, 0.02, -0.1 } }, { name = "PB", body = "ground" },
                { name = "motor", body = "body", p = { 0.03, 0.04, 0.02 } },
                { name = "O_t", body = "body", p = { 0.01, 0.02, 0.07 } } },
    elements = {
      { kind = "bushing", name = "bushing", marker_a = "PA", marker_b = "PB", K = { 2e6, 3e6, 5e6, 4e4, 5e4, 6e4 },
        C = { 2e3, 3e3, 5e3, 40, 50, 60 } },
      { kind = "actuator", name = "motor", marker = "motor", stator = "ground", dir = { 0.6, 0, 0.8 }, axis = "x",
        source = "constant", force = F },
    },
    operating_point = "O_t",
    trajectory = { segments = { { kind = "dwell", duration = 0.01 } } },
  }
end

-- Reference: H(f → 0) = Y K⁻¹ b equals the static compliance, the change of
-- the operating point's motion errors between the (nonlinear) equilibria with
-- and without a 1 N actuator force; 1e-5 of the largest component.
do
  local m0, m1 = bushing_model(0), bushing_model(1)
  local e0, e1 = m0:equilibrium().errors, m1:equilibrium().errors
  local r = m0:frf("motor", { 0, 1e-3, 1000 })
  local big = 0
  for i = 1, 6 do big = math.max(big, math.abs(e1[i] - e0[i])) end
  for i, o in ipairs(r.outputs) do
    check.near(r[o].re[1], e1[i] - e0[i], 1e-5 * big, "static compliance " .. o)
    check.near(r[o].re[2], e1[i] - e0[i], 1e-5 * big, "compliance at 1 mHz " .. o)
    check.near(r[o].magnitude[1], math.abs(e1[i] - e0[i]), 1e-5 * big, "magnitude " .. o)
  end
  check.ok(r.e_x.magnitude[3] < r.e_x.magnitude[1], "above resonance the response falls")
  check.ok(r.units[1] == "m/N" and r.units[4] == "rad/N", "units")
  print(("static compliance of the bushing model: e_x %.6e m/N (FRF at 0 Hz), %.6e m/N (equilibria)"):format(
    r.e_x.re[1], e1[1] - e0[1]))
end

-- on the H-type a y force drives a rigid body: |H_yy| = 1/(m_slider ω²)
do
  local r = model:frf("motor_y", { 0.1, 1 })
  check.near(r.e_y.magnitude[1], 1 / (12 * (2 * math.pi * 0.1) ^ 2), 1e-6 * r.e_y.magnitude[1], "H-type y mass line")
  check.near(math.abs(r.e_y.phase[1]), 180, 1e-3, "mass line phase")
  check.raises({ "singular", "no static compliance" }, function() model:frf("motor_y", { 0 }) end)
  check.raises({ "no actuator named 'motor_z'", "motor_x1, motor_x2, motor_y" }, function() model:frf("motor_z", { 1 }) end)
  check.raises({ "frequency 1" }, function() model:frf("motor_y", { -1 }) end)
end

-- ---- nanostage modes STAGE --------------------------------------------------
do
  local dir = tmp .. "/htype"
  local cli = require "nanostage.cli"
  check.ok(cli.main { "modes", "htype_reference", "-o", dir, "-n", "4", "--fmin", "10", "--fmax", "1000" } == 0, "modes runs")
  local f = assert(io.open(dir .. "/modes.json"))
  local j = ns.json.decode(f:read "a")
  f:close()
  check.ok(j.format == "nanostage-modes/1" and #j.modes == 18 and j.nrigid == 2, "modes.json")
  local n = 0
  for _ in io.lines(dir .. "/modes.csv") do n = n + 1 end
  check.ok(n == 19, "modes.csv: a header and 18 rows")
  for _, a in ipairs { "motor_x1", "motor_x2", "motor_y" } do
    check.ok(io.open(dir .. "/frf_" .. a .. ".csv") ~= nil and io.open(dir .. "/bode_" .. a .. ".svg") ~= nil, "FRF files of " .. a)
  end
  check.ok(cli.main { "modes" } == 2, "modes without a stage: usage")
  check.ok(cli.main { "modes", "htype_reference", "--bogus" } == 2, "modes with an unknown option")
  check.ok(cli.main { "modes", "no_such_stage", "-o", dir .. "-bad" } == 1, "modes with an unknown stage")
end

check.done "test_modes"
