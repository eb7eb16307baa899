-- S4 (STUDIES.md; paper §3.4, Fig. 18): foundation vibration — white-noise
-- floor excitation of several amplitudes, with flatness errors on all three
-- planes, nonlinear and constant bearings; the base clamped to the vibrating
-- floor (open loop on isolators the base's own drift swamps the errors; the
-- isolated base is run once for the record in the full mode).
--   nanostage study S4 [--quick] [-o DIR]
local ns = require "nanostage"
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"
local sweep = require "nanostage.sweep"
local trend = require "nanostage.trend"

local ctx = study.context "S4"
local stage = ns.stage "htype_reference"
local r = report.new "S4 Foundation vibrations (paper §3.4, Fig. 18)"
if not pcall(stage.get, stage, "environment") then
  r:section "Setup"
  r:para "The H-type template of this build has no floor-vibration parameter (issue 4)."
  r:section "Trend table"
  r:para "Not computed."
  r:section "Findings"
  r:finding { claim = "The errors grow with the vibration amplitude.", verdict = "not available",
    reason = "This build cannot excite the ground (templates/topology/htype.lua has no `environment` parameter)." }
  r:section "Figures"
  r:para "None."
  r:section "Data"
  r:para "None."
  return study.finish(ctx, r)
end

-- white displacement noise 1-80 Hz of chosen RMS in x, y, z, and 0.5 um random maps on every plane
local amps = ctx.quick and { 0, 0.03 } or { 0, 0.01, 0.03, 0.1 }
local files, envs, amp_of = {
  s4_planes = "kind: flatness\nname: s4_planes\nsource: \"S4 study [E]\"\nmap: random\ntolerance: 0.5 um\n"
    .. "lambda_min: 10 mm\nexponent: 2\nseed: 1\n",
}, {}, { quiet = 0 }
for _, a in ipairs(amps) do
  if a > 0 then
    local n = ("s4_white_%gum"):format(a):gsub("%.", "p")
    files[n] = ("kind: environment\nname: %s\nsource: \"S4 study: white displacement noise [E]\"\nvibration:\n"
      .. "  preset: custom\n  quantity: displacement\n  shape: white\n  band: [1 Hz, 80 Hz]\n"
      .. "  rms: {x: %g um, y: %g um, z: %g um}\n  seed: 1\n"):format(n, a, a, a)
    envs[#envs + 1], amp_of[n] = n, a
  else
    envs[#envs + 1] = "quiet"
  end
end
study.library(ctx, files)
local PLANES = { "flatness.bs_xy", "flatness.bs_x", "flatness.bm_y" }
for _, p in ipairs(PLANES) do stage:set(p, "s4_planes") end
local nl = sweep.one(stage, "environment", envs, study.sweep_opts(ctx, "nonlinear", { series = true }))
local cl
if not ctx.quick then
  local cst = stage:copy()
  cst:set("pads.model", "constant")
  cl = sweep.one(cst, "environment", envs, study.sweep_opts(ctx, "constant"))
end
local STD = { Sca = "std", Scw = "std", St = "std", PE = "std", SS = "std" }
local t = trend.table({ cases = nl.cases }, { { name = "amplitude", path = "environment", direction = "increasing",
  value = function(c) return amp_of[c.values.environment] end } }, { groups = { "Sca", "Scw", "St", "PE", "SS" }, stat = STD })
study.write(ctx, "trend.csv", trend.csv(t))
-- the isolated base for the record (full mode): quiet against the largest amplitude
local iso
if not ctx.quick then
  local si = ns.stage "htype_reference_isolated"
  for _, p in ipairs(PLANES) do si:set(p, "s4_planes") end
  iso = sweep.one(si, "environment", { "quiet", envs[#envs] }, study.sweep_opts(ctx, "isolated"))
end

r:section "Setup"
r:para("Stage `htype_reference` with its base clamped to the vibrating floor, open loop, scan–step–scan, "
  .. "0.5 µm PV random flatness maps on all three planes, white floor displacement noise 1–80 Hz of %s µm RMS in x, "
  .. "y and z (environments generated into `library/`; 400 seeded spectral components each), nonlinear and "
  .. "constant bearing models.%s STUDIES.md puts S4 on the isolators; open loop, the isolated base rocks and drifts "
  .. "under the scan's reactions by far more than any studied effect (%s), so the trend is computed on the clamped "
  .. "base, where the floor moves the base and the interferometers with it; the isolated case is reported below "
  .. "for the record.", table.concat(amps, ", "), ctx.quick and " Quick mode: no vibration and one amplitude." or "",
  iso and ("largest |e_x| " .. study.fmt(iso.cases[1].metrics.e_x.AL.maxabs, "e_x") .. " without vibration")
    or "about 0.8 mm of e_x, see the full mode")
r:section "Trend table"
r:para "The paper prints no table for S4; the computed trends as the amplitude increases, read from each phase's standard deviation (the vibration, not the scan's peaks):"
r:raw(trend.markdown(t, "floor vibration"))

r:section "Findings"
local first, last = nl.cases[1].metrics, nl.cases[#nl.cases].metrics
local sym_up, n = 0, 0
for _, s in ipairs(t.signals) do
  n = n + 1
  local c = t.rows[1].cells[s]
  if c.SS.symbol:match "↑" or c.PE.symbol:match "↑" or c.Scw.symbol:match "↑" then sym_up = sym_up + 1 end
end
r:finding { claim = "The errors grow with the vibration amplitude.",
  verdict = sym_up >= n / 2 and "reproduced" or (sym_up > 0 and "partly" or "not reproduced"),
  reason = ("The std in Scw, PE or SS rises with the amplitude for %d of %d signals (the others stay within 10 %%); "
    .. "from no vibration to %g µm RMS the PE std of e_x goes %s → %s, of e_y %s → %s, of e_z %s → %s.")
    :format(sym_up, n, amps[#amps], study.fmt(first.e_x.PE.std, "e_x"), study.fmt(last.e_x.PE.std, "e_x"),
      study.fmt(first.e_y.PE.std, "e_y"), study.fmt(last.e_y.PE.std, "e_y"), study.fmt(first.e_z.PE.std, "e_z"),
      study.fmt(last.e_z.PE.std, "e_z")) }
local function rise(s) return (last[s].SS.std or 0) - (first[s].SS.std or 0) end
local ctrl = math.max(rise "e_x", rise "e_y")
local nonc = math.max(rise "e_z", 0)
r:finding { claim = "x, y and Rz are disturbed most (open loop, the slider cannot stop accurately); z, Rx and Ry less, because the stiff bearings make the slider follow the base.",
  verdict = (ctrl > nonc and rise "e_thz" > math.max(rise "e_thx", rise "e_thy")) and "reproduced"
    or (ctrl > nonc and "partly" or "not reproduced"),
  reason = ("Rise of the SS std from no vibration to %g µm: e_x %s, e_y %s, e_θz %s against e_z %s, e_θx %s, e_θy %s. "
    .. "The motion axes have no elastic restraint, so the floor's motion, which the clamped base follows, is not "
    .. "followed by the slider, which only its feed-forward drives; in the guided directions the pads (tens of "
    .. "N/µm) tie the slider to the base. The floor noise here is translational (no ground rotation), so θz sees it "
    .. "only through the coupling of x and y into yaw, which our symmetric instance lacks.")
    :format(amps[#amps], study.fmt(rise "e_x", "e_x"), study.fmt(rise "e_y", "e_y"), study.fmt(rise "e_thz", "e_thz"),
      study.fmt(rise "e_z", "e_z"), study.fmt(rise "e_thx", "e_thx"), study.fmt(rise "e_thy", "e_thy")) }
local function gap(a, b)
  local d = 0
  for _, s in ipairs(t.signals) do
    for _, g in ipairs { "Sca", "Scw", "St", "PE" } do
      local x, y = study.value(a.metrics, s, g, "maxabs"), study.value(b.metrics, s, g, "maxabs")
      if x and y then d = math.max(d, math.abs(x - y)) end
    end
  end
  return d
end
if cl then
  local d0, d1 = gap(nl.cases[1], cl.cases[1]), gap(nl.cases[#nl.cases], cl.cases[#cl.cases])
  r:finding { claim = "The nonlinear–constant difference grows with the vibration (paper: to about 0.05–1.6 µm or µrad).",
    verdict = d1 > 1.1 * d0 and "reproduced" or "not reproduced",
    reason = ("Largest |nonlinear − constant| of a phase peak: %.4g nm/nrad without vibration, %.4g at %g µm RMS. %s")
      :format(d0 * 1e9, d1 * 1e9, amps[#amps], d1 > 1.1 * d0 and "The floor's motion moves the gaps further from "
        .. "their rated values, where the models part." or "Floor noise of this size moves the gaps by far less "
        .. "than the scan's own forces do (AB_bs_h), so it does not widen the difference; the paper's larger "
        .. "amplitudes are not given.") }
else
  r:para "Quick mode: the nonlinear–constant comparison runs in the full study only."
end
if iso then
  local q, v = iso.cases[1].metrics, iso.cases[2].metrics
  r:para("For the record, on the isolators: PE std of e_x %s without and %s with %g µm floor noise; SS peak of e_x "
    .. "%s and %s — the open-loop base's own motion (STUDIES.md, \"The reference stage\") dominates.",
    study.fmt(q.e_x.PE.std, "e_x"), study.fmt(v.e_x.PE.std, "e_x"), amps[#amps], study.fmt(q.e_x.SS.maxabs, "e_x"),
    study.fmt(v.e_x.SS.maxabs, "e_x"))
end
r:para(pcall(stage.get, stage, "servo") and "Closed loop: the servo exists in this build (issue 8, `servo_150hz`), but this study runs open loop as the paper does; S5 reports both." or "The closed-loop variant waits for the servo (issue 8): not available in this build.")

r:section "Figures"
local items = {}
for _, c in ipairs(nl.cases) do
  c.label = ("%g µm RMS"):format(amp_of[c.values.environment])
  items[#items + 1] = c
end
r:figure(plot.time_history(items, ctx.dir .. "/fig18_vibration.png", { title = "S4: floor vibration amplitudes (Fig. 18)" })
  :match "[^/]+$", "Error time histories for each floor-vibration amplitude (flatness errors on all planes).")
r:figure(plot.bars(nl.cases, ctx.dir .. "/bars.png", { title = "S4: phase maxima by amplitude", groups = { "Sca", "Scw", "St", "PE", "SS" } })
  :match "[^/]+$", "Largest |error| per phase by amplitude.")

r:section "Data"
r:para "- `trend.csv`; `sweeps/nonlinear.csv`, `sweeps/constant.csv`: every metric of every case; `library/`: the environments and maps."
study.finish(ctx, r)
