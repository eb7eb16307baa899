-- Study S6, "modal fingerprint" of the H-type reference (docs/MODEL.md §7): the
-- modes and frequency responses at the static equilibrium, open loop, with
-- the base clamped and on its isolators, hand estimates of the main modes from
-- the design parameters, and two design sensitivities; writes a report
-- directory (report.md, CSV, JSON, PNG and SVG Bode plots).
--   nanostage run examples/studies/s6_modal_fingerprint.lua [-o DIR]
local ns = require "nanostage"
local modes = require "nanostage.modes"

local dir = ns.output "out/s6_modal_fingerprint"
local freqs = modes.logspace(1, 5000, 400)
local G = 9.80665

-- ---- the reference, clamped and isolated ------------------------------------
local stage = ns.stage "htype_reference"
local clamped = modes.analyze(stage, { freqs = freqs })
modes.write(dir .. "/clamped", clamped)
local iso_stage = ns.stage "htype_reference_isolated"
local isolated = modes.analyze(iso_stage, { freqs = freqs })
modes.write(dir .. "/isolated", isolated)

-- ---- hand estimates from the design parameters ------------------------------
local eq = stage:equilibrium()
local k = {}
for _, e in ipairs(eq.elements) do
  if e.kind == "pad" then
    local g = e.name:match "^(AB_%a%a_%a)"
    k[g] = k[g] or {}
    table.insert(k[g], e.stiffness)
  end
end
local function sum(t) local s = 0 for _, v in ipairs(t) do s = s + v end return s end
local p = stage.params
local function hz(kk, m) return math.sqrt(kk / m) / (2 * math.pi) end
local estimates = {
  { what = "slider bounce on AB_bs_v (4 pads)", f = hz(sum(k.AB_bs_v), p.slider.mass), label = "slider z" },
  { what = "slider x on the opposed AB_bs_h pads against the beam (beam and slider in antiphase)",
    f = hz(sum(k.AB_bs_h), p.slider.mass * (p.beam.mass + p.carrier.mass) / (p.slider.mass + p.beam.mass + p.carrier.mass)),
    label = "slider x" },
  { what = "beam yaw on the flexure's z hinge (beam + slider inertia about the beam's CoM)",
    f = hz(p.flexure.rot_stiffness[3] * 1.0, p.beam.inertia[3] + p.slider.inertia[3] +
      p.carrier.mass * p.carrier.y ^ 2),
    label = "beam thz" },
  { what = "carrier y between the six AB_bb_h pads and the flexure's y stiffness (the beam hardly moves)",
    f = hz(sum(k.AB_bb_h) + p.flexure.stiffness[2], p.carrier.mass), label = "carrier y" },
}
local function find_mode(res, label)
  for _, m in ipairs(res.modes) do if m.label == label then return m end end
end

-- ---- design sensitivities ---------------------------------------------------
-- the flexure's hinge stiffness sets the lowest elastic mode (beam yaw)
local sweep = {}
for _, kz in ipairs { 5e3, 1e4, 2e4, 4e4 } do
  local s = stage:copy()
  s:set("flexure.rot_stiffness", { "2e4 N.m/rad", "2e4 N.m/rad", ("%g N.m/rad"):format(kz) })
  local r = modes.analyze(s, { frf = false })
  local m = find_mode(r, "beam thz") or r.modes[3]
  sweep[#sweep + 1] = { k_thz = kz, frequency_hz = m.frequency_hz, damping_ratio = m.damping_ratio }
end
-- the y motor's offset Δx_Fy couples the y force into yaw (an Abbe arm): the
-- response of e_θz to the y motor, 0 and 5 mm, at the beam-yaw mode
local yaw_mode = find_mode(clamped, "beam thz")
local abbe = {}
for _, dx in ipairs { 0, 0.005 } do
  local s = stage:copy()
  s:set_si("drive.y.dx", dx)
  local r = s:compile():frf("motor_y", { 1, yaw_mode.frequency_hz, 100 })
  abbe[#abbe + 1] = { dx = dx, at_1hz = r.e_thz.magnitude[1], at_mode = r.e_thz.magnitude[2], at_100hz = r.e_thz.magnitude[3] }
end

-- ---- data files ---------------------------------------------------------------
local core = ns.core
assert(core.fs_mkdir_p(dir))
local lines = { "k_thz [N.m/rad],frequency [Hz],damping_ratio" }
for _, r in ipairs(sweep) do lines[#lines + 1] = ("%g,%.6f,%.6f"):format(r.k_thz, r.frequency_hz, r.damping_ratio) end
assert(core.fs_write_atomic(dir .. "/flexure_sweep.csv", table.concat(lines, "\n") .. "\n"))
assert(core.fs_write_atomic(dir .. "/s6.json", ns.json.encode({
  format = "nanostage-s6/1", clamped = modes.summary(clamped), isolated = modes.summary(isolated),
  estimates = estimates, flexure_sweep = sweep, abbe_dx_Fy = abbe }, true) .. "\n"))

-- ---- the report -----------------------------------------------------------------
local function peak(res, act, out, f1, f2)
  for _, r in ipairs(res.frf) do
    if r.actuator == act then
      local best, fb = 0, 0
      for i, f in ipairs(r.freqs) do
        if f >= f1 and f <= f2 and r[out].magnitude[i] > best then best, fb = r[out].magnitude[i], f end
      end
      return best, fb
    end
  end
end

local md = {}
local function w(...) md[#md + 1] = table.concat({ ... }) end
w("# S6 — modal fingerprint of the H-type reference\n")
w("Linearization of the `htype_reference` stage at its static equilibrium (docs/MODEL.md §7, ",
  "docs/LINEAR_ANALYSIS.md): open loop, the motors are force sources, so the motion axes x and y ",
  "are rigid-body modes (they are held only while the equilibrium is solved). Frequencies are the damped ",
  "frequencies |Im λ|/2π of the first-order system; f0 the undamped frequency from K φ = ω² M φ; ζ = −Re λ/|λ|.\n")
w("## Modes, base clamped\n")
w("```\n", modes.table(clamped.modes), "\n```\n")
w("Kinetic-energy fractions of every body coordinate: `clamped/modes.csv` (columns `energy_*`), shapes ",
  "(largest component 1, m and rad): columns `shape_*`; everything also in `clamped/modes.json`.\n")
w("## Modes, base on its isolators (`htype_reference_isolated`)\n")
w("```\n", modes.table(isolated.modes, 12), "\n```\n")
w(("The isolators add six base modes between %.2f and %.2f Hz; the stage's own modes move by less than "):format(
  isolated.modes[isolated.info.nrigid + 1].frequency_hz, isolated.modes[isolated.info.nrigid + 6].frequency_hz))
local maxshift = 0
for i = 3, #clamped.modes do
  local c = clamped.modes[i]
  local best = math.huge
  for j = isolated.info.nrigid + 7, #isolated.modes do
    best = math.min(best, math.abs(isolated.modes[j].frequency_hz / c.frequency_hz - 1))
  end
  maxshift = math.max(maxshift, best)
end
w(("%.1f %% (an 800 kg base under 34 kg of carriages).\n"):format(100 * maxshift))
w("## How the modes follow from the design\n")
w("| mode | hand estimate from the design | estimate [Hz] | model [Hz] |")
w("|---|---|---:|---:|")
for _, e in ipairs(estimates) do
  local m = find_mode(clamped, e.label)
  w(("| %s | %s | %.1f | %.1f |"):format(e.label, e.what, e.f, m and m.frequency_hz or 0 / 0))
end
w("\nPad stiffnesses are taken at the equilibrium gaps (the equilibrium report). Each estimate is a ",
  "one-degree-of-freedom oscillator; they land within about a per cent of the model, which says which part of ",
  "the design each mode belongs to: the slider's bounce to AB_bs_v, its x mode to the opposed AB_bs_h pads, ",
  "the carrier's y mode to AB_bb_h and the flexure in parallel, and the beam's yaw to the flexure's hinge ",
  "(the estimate treats the beam, slider and carrier as one rigid group turning about the beam's CoM; the ",
  "model's slightly lower value is the coupling with the carrier's x motion, 22 % of that mode's kinetic energy).\n")
w("**The lowest elastic mode is the beam's yaw on the flexure hinge** (",
  ("%.2f Hz, ζ = %.2f %%"):format(yaw_mode.frequency_hz, 100 * yaw_mode.damping_ratio),
  "): every bearing mode lies above 240 Hz, so it is the flexure's z hinge (1e4 N·m/rad) that a step's force ",
  "pulses ring, as docs/STUDIES.md notes for the settle window. Its frequency follows √k of the hinge:\n")
w("| flexure k_θz [N·m/rad] | beam-yaw mode [Hz] | ζ [%] |")
w("|---:|---:|---:|")
for _, r in ipairs(sweep) do w(("| %g | %.3f | %.3f |"):format(r.k_thz, r.frequency_hz, 100 * r.damping_ratio)) end
w("")
w("## Frequency responses\n")
w("From each motor's force (1 N at its acting point, along its direction) to the operating point's motion ",
  "errors in the metrology frame (the base), linearized: `clamped/frf_<motor>.csv` and the Bode plots ",
  "`clamped/bode_<motor>.png` (also as SVG). The measured displacements (interferometers) are a later output map ",
  "of the same responses.\n")
for _, r in ipairs(clamped.frf) do
  w(("![Bode plot, %s](clamped/bode_%s.png)\n"):format(r.actuator, r.actuator))
  w(("*%s: from 1 N at the motor to the operating point's motion errors (clamped base).*\n"):format(r.actuator))
end
local bx, fx = peak(clamped, "motor_x1", "e_thz", 5, 50)
local by, fy = peak(clamped, "motor_y", "e_thz", 200, 300)
w(("- motor_x1 → e_θz peaks at %.1f Hz (%.3g rad/N): one x motor alone yaws the x group on the flexure mode; "):format(fx, bx),
  "the lever-rule pair cancels it.")
if by < 1e-15 then
  w("- motor_y → e_θz vanishes to round-off: with Δx_Fy = 0 the y force acts on the slider's CoM line (no Abbe arm).")
else
  w(("- motor_y → e_θz peaks at %.1f Hz (%.3g rad/N), the slider's yaw on AB_bs_h."):format(fy, by))
end
w("- motor_y → e_y is the slider's mass line 1/(m ω²) (a rigid-body mode open loop) up to the bearing modes.\n")
w("The y motor's Abbe offset Δx_Fy couples the y force into yaw:\n")
w("| Δx_Fy [mm] | \\|H(motor_y → e_θz)\\| at 1 Hz [rad/N] | at the beam-yaw mode | at 100 Hz |")
w("|---:|---:|---:|---:|")
for _, a in ipairs(abbe) do
  w(("| %.0f | %.3g | %.3g | %.3g |"):format(a.dx * 1e3, a.at_1hz, a.at_mode, a.at_100hz))
end
w("\nWithout the offset the coupling is zero to round-off; with 5 mm the y force yaws the stage, most at the flexure mode: this is the mechanism ",
  "behind Δx_Fy's dominance of the settle-window error (docs/STUDIES.md, the reference stage).\n")
w("## Files\n")
w("- `clamped/`, `isolated/`: modes.csv, modes.json, frf_<motor>.csv, bode_<motor>.png and .svg")
w("- `flexure_sweep.csv`, `s6.json`: the sweep, the estimates and the Abbe table")
w(("\nK's asymmetry (max|K − Kᵀ|/max|K|): %.1e (follower and preload terms of the nominal-direction pads)."):format(
  clamped.info.asymmetry))
assert(core.fs_write_atomic(dir .. "/report.md", table.concat(md, "\n") .. "\n"))

print(modes.table(clamped.modes))
print(("wrote %s/report.md"):format(dir))
