-- Interferometers in the model (docs/MODEL.md §3, §6): the optics alone through
-- core.interferometer_eval, the H-type 2 + 1 layout (channels, eq. 17), its
-- measurement-result errors (Abbe terms of the slider's yaw only, converged),
-- outputs and dump, a six-DOF 3 + 3 layout, and bad input naming the channel.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

-- the optics alone. Reference (docs/MODEL.md §3.1): an aligned mirror at D_0 gives
-- L = 4 (D_0 + L_n); a translation Δ along the beam reads Δ (1e-15 m); a tilt θ
-- about x_I through R's axis reads −(D_0 + L_n) θ² to O(θ³)
do
  local ch = { name = "T", L_n = 0.025, x_A = 0.00635, y_A = 0 }
  local r = core.interferometer_eval(ch, { p = { 0, 0, 0.3 } })
  check.near(r.L, 4 * (0.3 + 0.025), 1e-15, "aligned path 4 (D_0 + L_n)")
  check.near(r.reading, 0, 1e-16, "aligned mirror at its nominal distance reads 0")
  for _, d in ipairs { 1e-9, -3e-7, 2e-4 } do
    local t = core.interferometer_eval(ch, { p = { 0, 0, 0.3 + d } }, { p = { 0, 0, 0.3 } })
    check.near(t.reading, d, 1e-15, ("translation %g m reads itself"):format(d))
  end
  local th = 1e-4
  local c, s = math.cos(th), math.sin(th)
  local tilt = core.interferometer_eval(ch, { p = { 0, 0, 0.3 }, R = { 1, 0, 0, 0, c, -s, 0, s, c } })
  check.near(tilt.reading, -(0.3 + 0.025) * th * th, 1e-3 * 0.325 * th * th, "tilt: cosine term −(D_0 + L_n) θ²")
  check.ok(#tilt.B == 3 and #tilt.hit_E == 2 and tilt.cos_B < 1, "path points and hit points")
  check.raises({ "beam misses mirror", "'T'" }, core.interferometer_eval,
    { name = "T", L_n = 0.025, x_A = 0.00635, half_x = 0.005 }, { p = { 0, 0, 0.3 } })
end

-- the H-type layout: X on a one-axis, Y1/Y2 on a two-axis interferometer on
-- the base, mirrors on the slider; the general solver reduces to eq. 17
local stage = ns.stage "htype_reference"
local model = stage:compile()
local D_b = stage:get("metrology.y.beam_spacing") or 0.019
do
  local chans = model:channels()
  check.ok(#chans == 3 and chans[1].name == "X" and chans[2].name == "Y1" and chans[3].name == "Y2", "channels X, Y1, Y2")
  check.ok(chans[1].body == "ground" and chans[1].mirror_body == "slider", "on the base (clamped: ground), mirror on the slider")
  check.near(chans[2].hit[1], D_b / 2, 1e-15, "Y1 on the +x side")
  for _, c in ipairs(chans) do check.near(c.hit[3], 0, 1e-15, c.name .. " at the operating point's height") end
  local S = model:solver_matrix()
  local S17 = { { 1, 0, 0 }, { 0, 0.5, 0.5 }, { 0, 1 / D_b, -1 / D_b } }
  check.ok(table.concat(S.dofs, ",") == "x,y,thz" and table.concat(S.channels, ",") == "X,Y1,Y2", "S: rows and columns")
  for i = 1, 3 do
    for j = 1, 3 do check.near(S[i][j], S17[i][j], 1e-12 * math.max(1, math.abs(S17[i][j])), ("S[%d][%d] = eq. 17"):format(i, j)) end
  end
  local desc = ns.json.decode(ns.json.encode(stage:description()))
  check.ok(#desc.sensors.interferometers == 2 and #desc.sensors.solver.channels == 3, "the dump includes the sensors")
end

-- the run. Reference (first order, docs/MODEL.md §3.3): the beams are fixed on the
-- base and at O's height, S is built at the nominal pose, so after the
-- trajectory has moved O by (s_x, s_y) a yaw θz of the slider reads
-- e_mx = s_y θz, e_my = −s_x θz, e_mθz = 0; pitch and roll leak nothing. The
-- second-order remainder is below (D_0 + L_n + 1 m) θ² ≈ 2e-12 m here.
local run = stage:simulate {}
local c = {}
for _, n in ipairs { "x", "y", "e_thx", "e_thy", "e_thz", "X", "Y1", "Y2", "m_x", "m_y", "m_thz", "e_mx", "e_my",
                     "e_mthz", "e_x", "e_y" } do c[n] = run:column(n) end
do
  local worst, big, rot = { 0, 0, 0 }, 0, 0
  for i = 1, #c.x do
    local th = c.e_thz[i]
    rot = math.max(rot, math.abs(th))
    local tol = 2e-12 + 1.7 * th * th
    local r = { c.e_mx[i] - c.y[i] * th, c.e_my[i] + c.x[i] * th, c.e_mthz[i] }
    for k = 1, 3 do worst[k] = math.max(worst[k], math.abs(r[k]) / tol) end
    big = math.max(big, math.abs(c.e_my[i]))
  end
  for k, n in ipairs { "e_mx − s_y θz", "e_my + s_x θz", "e_mθz" } do
    check.ok(worst[k] <= 1, ("%s within its second-order bound (worst ratio %.3g)"):format(n, worst[k]))
  end
  check.ok(big > 1e-9 and rot > 1e-8, ("the yaw (%.3g nrad) shows as e_my up to %.3g nm"):format(rot * 1e9, big * 1e9))
  print(("H-type: max |θz| %.4g nrad, max |e_my| %.4g nm; residual ratios to the bound %.3g %.3g %.3g")
    :format(rot * 1e9, big * 1e9, worst[1], worst[2], worst[3]))
end

-- measured = S · readings (eq. 17 for this layout)
for i = 1, #c.X, 97 do
  check.near(c.m_x[i], c.X[i], 1e-18, "m_x = X")
  check.near(c.m_y[i], 0.5 * (c.Y1[i] + c.Y2[i]), 1e-17, "m_y = (Y1 + Y2)/2")
end

-- convergence: tolerances ×0.1 change no SB or PE metric of e_m by more than 1 % or 0.01 nm (nrad)
do
  local tight = stage:simulate { tol_scale = 0.1 }
  local mb, mt = run:metrics(), tight:metrics()
  local worst = check.converged(mb, mt, { "e_mx", "e_my", "e_mthz", "X", "Y1", "Y2" })
  print(("convergence: largest change of an e_m / reading SB or PE metric under tolerances x0.1: %.3g nm"):format(worst * 1e9))
end

-- outputs: columns with units, metrics and SB values in the summary
do
  local dir = check.tmpdir "ifm"
  run:write(dir)
  local f = assert(io.open(dir .. "/timeseries.csv"))
  local header = f:read "l"
  f:close()
  check.ok(header:find("t [s],phase,x [m],y [m],e_x [m]", 1, true) == 1, "CSV header prefix")
  for _, h in ipairs { "X [m]", "Y1 [m]", "Y2 [m]", "m_x [m]", "m_thz [rad]", "e_mx [m]", "e_my [m]", "e_mthz [rad]" } do
    check.ok(header:find(h, 1, true), "CSV column " .. h)
  end
  local sf = assert(io.open(dir .. "/summary.json"))
  local summary = assert(ns.json.decode(sf:read "a"))
  sf:close()
  check.ok(summary.metrics.e_mx.PE.std ~= nil and summary.metrics.Y1.AL.max ~= nil, "summary: sensor metrics")
  check.ok(summary.equilibrium.sb.e_mx ~= nil and summary.equilibrium.sb.X ~= nil, "summary: sensor SB values")
  check.ok(run:table():find("e_mthz [nrad]", 1, true), "the phase table lists the measurement errors")
  for _, n in ipairs { "timeseries.csv", "summary.json" } do os.remove(dir .. "/" .. n) end
  os.remove(dir)
  local again = require("nanostage.run").from_model(core.model(ns.json.decode(ns.json.encode(stage:description()))), "dump")
  check.ok(again:metrics().e_my.PE.std == run:metrics().e_my.PE.std, "a run from the dump reproduces e_my")
end

-- a six-DOF 3 + 3 layout from the library on one body held by a bushing whose
-- preload W0 deflects it by ~1 nm and ~0.1 µrad: the equilibrium's measured
-- DOFs equal the true ones to second order (< 1e-12 m, rad)
local function small_model(sensors)
  return {
    bodies = { { name = "slider", mass = 10, inertia = { 0.1, 0.1, 0.2 }, r0 = { 0, 0, 0.05 } } },
    markers = { { name = "O", body = "slider", p = { 0, 0, 0.03 } }, { name = "k_a", body = "slider" },
                { name = "k_b", body = "ground", p = { 0, 0, 0.05 } } },
    elements = { { kind = "bushing", name = "spring", marker_a = "k_a", marker_b = "k_b",
                   K = { 1e6, 1e6, 1e6, 1e4, 1e4, 1e4 }, W0 = { 1e-3, -2e-3, 1.5e-3, 1e-3, -2e-3, 1.5e-3 } } },
    trajectory = { t_pe = 0.1, segments = { { kind = "dwell", duration = 0.01 } } },
    operating_point = "O",
    sensors = sensors,
  }
end
do
  ns.template.register_kinds()
  local layout = ns.template.load("sensor_layout")
  local lay = ns.library.load("sensor_layout", "layout_3p3")
  local sensors = layout.describe(lay, { load = ns.library.load },
    { body = "ground", body_origin = { 0, 0, 0 }, mirror_body = "slider", mirror_origin = { 0, 0, 0.05 }, op = { 0, 0, 0.08 } })
  local m = core.model(small_model(sensors))
  local S = m:solver_matrix()
  check.ok(#S == 6 and #S[1] == 6 and S.cond < 100, ("3 + 3: S is 6 × 6 (cond %.3g)"):format(S.cond))
  local eq = assert(m:equilibrium())
  local worst, size = 0, 0
  for _, d in ipairs { "x", "y", "z", "thx", "thy", "thz" } do
    worst = math.max(worst, math.abs(eq.values["e_m" .. d]))
    size = math.max(size, math.abs(eq.values["m_" .. d]))
  end
  check.ok(size > 1e-10 and worst < 1e-12, ("3 + 3: deflection %.3g recovered to %.3g"):format(size, worst))
  print(("3 + 3 layout: static deflection up to %.3g (m, rad) measured to %.3g"):format(size, worst))
end

-- bad input: each message names the channel
do
  local base = small_model(nil)
  local function with(mod)
    local d = ns.json.decode(ns.json.encode(base))
    d.sensors = {
      interferometers = { { name = "ifm_x", body = "ground", pose = { p = { -0.3, 0, 0.08 }, R = { 0, 0, 1, 1, 0, 0, 0, 1, 0 } },
        mirror = { body = "slider", pose = { p = { -0.1, 0, 0.03 }, R = { 0, 0, 1, 1, 0, 0, 0, 1, 0 } }, half_x = 0.05 },
        channels = { { name = "X1", L_n = 0.025, x_A = 0.00635 }, { name = "X2", L_n = 0.025, x_A = 0.00635,
                       sub = { p = { 0.02, 0, 0 } }, mirror_sub = { p = { 0.02, 0, 0 } } } } } },
      solver = { channels = { "X1", "X2" }, dofs = { "x", "thz" } },
    }
    mod(d)
    return d
  end
  check.ok(core.model(with(function() end)):solver_matrix() ~= nil, "the valid two-channel layout builds")
  local function fails(subs, mod) return check.raises(subs, core.model, with(mod)) end
  -- the compile's sensor step names itself ("sensors: ", from the kernel, not guessed from the text)
  print(fails({ "model description: sensors: displacement solver", "rank", "X1, X2", "cannot resolve", "z" },
    function(d) d.sensors.solver.dofs = { "x", "z", "thz" } end))
  print(fails({ "model description: sensors: displacement solver: the model has no operating point to measure" },
    function(d) d.operating_point = nil end))
  print(fails({ "no body named 'nope'", "'X1'", "'X2'" }, function(d) d.sensors.interferometers[1].body = "nope" end))
  print(fails({ "mirror.body", "no body named 'table'", "'X1'" }, function(d) d.sensors.interferometers[1].mirror.body = "table" end))
  print(fails({ "sensors: interferometer 'ifm_x' at the nominal pose", "beam misses mirror", "channel 'X2'" }, function(d)
    local ch = d.sensors.interferometers[1].channels[2]
    ch.sub.p[1], ch.mirror_sub.p[1] = 0.06, 0
  end))
  print(fails({ "no channel named 'X3'" }, function(d) d.sensors.solver.channels[2] = "X3" end))
  print(fails({ "channel 'X1'", "L_n", "missing number" }, function(d) d.sensors.interferometers[1].channels[1].L_n = nil end))
  print(fails({ "'e_mx'", "run columns" }, function(d) d.sensors.interferometers[1].channels[1].name = "e_mx" end))
  print(fails({ "not a rotation" }, function(d) d.sensors.interferometers[1].pose.R = { 1, 0, 0, 0, 1, 0, 0, 0, 2 } end))

  -- a beam that misses its mirror during the run: the run fails naming the channel and the time
  local s = ns.stage "htype_reference"
  s:set("metrology.y.mirror_length", "150 mm")
  local msg = check.raises({ "beam misses mirror", "channel 'Y", "t = " }, function() return s:simulate {} end)
  print(msg)
end

check.done "test_interferometers"
