-- The servo on the stages (docs/SERVO.md): the H-type tracks better as the
-- bandwidth rises (true-pose feedback, no disturbances); with `surface` pad
-- normals on the rocking isolated base the open-loop carriages slide by
-- millimetres while the closed loop stays bounded; with interferometer
-- feedback a roll (Rx) of the slider read through a beam-height Abbe arm
-- becomes a y motion error; convergence under tenfold tighter tolerances;
-- the outputs (u_*, te_*, settling, saturation); bad input.
local ns = require "nanostage"
local check = require "check"

local function closed(name, opts)
  local s = ns.stage(name)
  s:set("servo", "servo_150hz")
  if opts then s:set("servo_options", opts) end
  return s
end

-- 1. errors fall as the bandwidth rises: the isolated reference (its base
-- rocks under the reaction forces; no floor vibration, no flatness error),
-- true-pose feedback, x and y at bw, yaw at bw/3
local prev
for _, bw in ipairs { 50, 100, 150 } do
  local m = closed("htype_reference_isolated", { measured = "true_pose", bandwidth = bw,
                                                   axes = { thz = { bandwidth = bw / 3 } } }):simulate {}:metrics()
  local v = { e_x = m.e_x.PE.maxabs, e_y = m.e_y.AL.rms, e_thz = m.e_thz.AL.rms }
  print(("bandwidth %3d Hz: e_x PE max|.| %.3f nm, e_y AL rms %.3f nm, e_thz AL rms %.3f nrad"):format(bw,
    v.e_x * 1e9, v.e_y * 1e9, v.e_thz * 1e9))
  if prev then
    for k, x in pairs(v) do check.ok(x < 0.8 * prev[k], ("%s falls from %g to %g as the bandwidth rises"):format(k, prev[k], x)) end
  end
  prev = v
end

-- 2. surface normals on the isolated base: open loop slides, closed loop holds
do
  local open = ns.stage "htype_reference_isolated"
  open:set("pads.direction", "surface")
  local mo = open:simulate {}:metrics()
  local cl = ns.stage "htype_reference_closed_loop"
  cl:set("pads.direction", "surface")
  local mc = cl:simulate {}:metrics()
  print(("surface normals, isolated base: e_x AL max|.| open %.3f mm, closed %.3f um; e_y open %.3f mm, closed %.3f um")
    :format(mo.e_x.AL.maxabs * 1e3, mc.e_x.AL.maxabs * 1e6, mo.e_y.AL.maxabs * 1e3, mc.e_y.AL.maxabs * 1e6))
  check.ok(mo.e_x.AL.maxabs > 1e-3, "open loop slides by more than 1 mm in x")
  check.ok(mc.e_x.AL.maxabs < 5e-6 and mc.e_y.AL.maxabs < 5e-6, "closed loop stays within 5 um")
  check.ok(mc.e_x.PE.maxabs < 1e-7 and mc.e_y.PE.maxabs < 1e-6, "closed loop settles after the step")
end

-- 3. Abbe: the y beams 20 mm above the operating point read −dz·θx; the loop
-- holds the reading, so the slider moves by +dz·θx in y (the y motor's
-- acting point 20 mm above the slider's CoM rolls it during the step)
do
  local runs = {}
  for _, dz in ipairs { 0, 0.02 } do
    for _, loop in ipairs { "open", "closed" } do
      local s = loop == "closed" and closed "htype_reference" or ns.stage "htype_reference"
      s:set("drive.y.dz", "20 mm")
      s:set_si("metrology.y.dz", dz)
      runs[loop .. dz] = s:simulate {}
    end
  end
  -- least-squares slope of Δe_y on dz·θx over the step (1 when the loop
  -- follows the reading), and the open loop's Δe_y
  local function slope(r, dy, a)
    local ph, sxy, sxx = r:column "phase", 0, 0
    for i, p in ipairs(ph) do
      if p == "step" then sxy, sxx = sxy + dy(i) * a(i), sxx + a(i) ^ 2 end
    end
    return sxy / sxx, math.sqrt(sxx)
  end
  local c0, c1 = runs.closed0:column "e_y", runs["closed0.02"]:column "e_y"
  local thx = runs["closed0.02"]:column "e_thx"
  local k, norm = slope(runs["closed0.02"], function(i) return c1[i] - c0[i] end, function(i) return 0.02 * thx[i] end)
  local o0, o1 = runs.open0:column "e_y", runs["open0.02"]:column "e_y"
  local ko = slope(runs["open0.02"], function(i) return o1[i] - o0[i] end, function(i) return 0.02 * thx[i] end)
  local mt = runs["closed0.02"]:metrics()
  print(("Abbe (Rx through a 20 mm beam height): slope of Δe_y on dz·θx over the step: closed %.4f, open %.3g; "
    .. "dz·θx St max|.| %.3f nm"):format(k, ko, 0.02 * mt.e_thx.St.maxabs * 1e9))
  check.ok(norm > 0 and 0.02 * mt.e_thx.St.maxabs > 1e-8, "the step rolls the slider")
  check.near(k, 1.0, 0.1, "closed loop: Δe_y = dz·θx (the loop follows the wrong reading)")
  check.ok(math.abs(ko) < 1e-3, "open loop: the beam height changes no motion")
  local em = runs["closed0.02"]:metrics().e_my.St.maxabs
  check.ok(em > 1e-8, ("the measurement error e_my shows the roll (%.3g nm)"):format(em * 1e9))
end

-- 4. converged: the closed-loop reference under tolerances x0.1
do
  local s = ns.stage "htype_reference_closed_loop"
  local a, b = s:simulate {}, s:simulate { tol_scale = 0.1 }
  local ma, mb = a:metrics(), b:metrics()
  local worst = check.converged(ma, mb, { "e_x", "e_y", "e_thz", "e_z", "e_thx", "e_thy", "te_x", "te_y", "te_thz",
                                           "e_mx", "e_my" }, { "PE", "St", "SB" })
  print(("closed-loop convergence: largest change of an SB/St/PE metric under tolerances x0.1: %.3g nm"):format(worst * 1e9))

  -- outputs: commands and errors in the CSV, settling and saturation in the summary
  local dir = ns.output(check.tmpdir "servo")
  a:write(dir)
  local f = assert(io.open(dir .. "/timeseries.csv"))
  local header = f:read "l"
  f:close()
  check.ok(header:find("u_x [N],u_y [N],u_thz [N.m],te_x [m],te_y [m],te_thz [rad]", 1, true), "CSV: " .. header)
  local sf = assert(io.open(dir .. "/summary.json"))
  local sum = assert(ns.json.decode(sf:read "a"))
  sf:close()
  for _, n in ipairs { "timeseries.csv", "summary.json" } do os.remove(dir .. "/" .. n) end
  os.remove(dir)
  check.ok(sum.servo.mode == "continuous" and sum.servo.axes.x.bandwidth == 150 and sum.servo.axes.thz.bandwidth == 50,
    "summary: servo gains")
  check.ok(sum.servo.motors.motor_x1.limit == 250 and sum.servo.motors.motor_x1.max_abs < 250, "summary: motor limits")
  check.ok(#sum.settling.steps == 1 and sum.settling.window.x == 1e-8, "summary: one step, 10 nm window")
  local st = sum.settling.steps[1]
  print(("settling into ±10 nm after the step: e_x %s s, e_y %s s, te_y %s s"):format(tostring(st.e_x), tostring(st.e_y),
    tostring(st.te_y)))
  check.ok(st.e_x ~= nil and st.te_y ~= nil and st.t_end > 0, "settling entries (a time, or false: not settled)")
  check.ok(sum.metrics.te_y.PE.std ~= nil, "tracking errors per phase")
end

-- 5. the sampled controller at 10 kHz agrees with the continuous one
do
  local c = closed("htype_reference", { measured = "true_pose" }):simulate {}
  local s = closed("htype_reference", { measured = "true_pose", mode = "sampled", rate = "10 kHz" })
  s:set("solver.integrator", "erk")
  local r = s:simulate {}
  local mc, ms = c:metrics(), r:metrics()
  print(("sampled 10 kHz vs continuous: e_x St max|.| %.3f / %.3f nm, e_thz %.3f / %.3f nrad, %.2f s"):format(
    ms.e_x.St.maxabs * 1e9, mc.e_x.St.maxabs * 1e9, ms.e_thz.St.maxabs * 1e9, mc.e_thz.St.maxabs * 1e9, r:stats().wall_s))
  check.near(ms.e_x.St.maxabs, mc.e_x.St.maxabs, 0.05 * mc.e_x.St.maxabs, "sampled ≈ continuous (x)")
  check.near(ms.e_thz.St.maxabs, mc.e_thz.St.maxabs, 0.05 * mc.e_thz.St.maxabs, "sampled ≈ continuous (θz)")
  -- clamped base, true pose: every error settles into ±10 nm (nrad) within the settle window
  local st = c:settling().steps[1]
  print(("clamped, true pose: settling after the step e_x %.4f s, e_y %.4f s, e_thz %.4f s"):format(st.e_x, st.e_y, st.e_thz))
  for _, n in ipairs { "e_x", "e_y", "e_thz", "te_x", "te_y", "te_thz" } do
    check.ok(type(st[n]) == "number" and st[n] < 0.5, n .. " settles within the settle window")
  end
end

-- 6. bad input
check.raises({ "servo: rate 20000 Hz is above the sample rate 10000 Hz" }, function()
  closed("htype_reference", { mode = "sampled", rate = "20 kHz" }):compile()
end)
check.raises({ "servo on axis y: the model has no motor along y" }, function()
  local s = ns.stage "single_axis_reference"
  s:set("servo", "servo_50hz")
  s:set("servo_options", { axes = { y = { control = "on" } } })
  s:compile()
end)
check.raises({ "servo on axis θz: the yaw moment is steered by two x motors or more, the model has 1" }, function()
  local s = ns.stage "stacked_xy_reference"
  s:set("servo", "servo_50hz")
  s:set("servo_options", { axes = { thz = { control = "on" } } })
  s:compile()
end)
check.raises({ "unknown servo 'servo_15hz'" }, function() ns.stage("htype_reference"):set("servo", "servo_15hz") end)
check.raises({ "servo unstable on axis y at t = " }, function()
  -- negative damping: kd < 0 (ζ = −0.2 at 50 Hz on the 12 kg slider)
  local w = 2 * math.pi * 50
  closed("htype_reference", { measured = "true_pose",
    axes = { y = { kp = 12 * w * w, ki = 0, kd = -2 * 0.2 * 12 * w, tau = "0.1 ms" } } }):simulate {}
end)

-- 7. the other topologies accept a servo (true pose: no interferometers)
do
  local s = ns.stage "single_axis_reference"
  s:set("servo", "servo_50hz")
  local r = s:simulate {}
  check.ok(r:column("u_x") ~= nil and r:metrics().te_x.AL.maxabs < 1e-8, "single axis: closed loop runs")
end

check.done "test_servo"
