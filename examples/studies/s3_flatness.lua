-- S3 (docs/STUDIES.md; paper §3.3, Fig. 17, Table 4): flatness errors of the
-- motion planes e_f_bs_xy, e_f_bs_x and e_f_bm_y, each alone, and the
-- nonlinear against the constant bearing model with all three.
--   nanostage study S3 [--quick] [-o DIR]
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"

local ns = require "nanostage"
local ctx, stage = study.context("S3", "htype_reference")
local r = report.new "S3 Flatness errors of the motion planes (paper §3.3, Fig. 17, Table 4)"
local PAPER_MD = [[
| flatness ↓ | e_x | e_y | e_θz | e_z | e_θx | e_θy | e_mx | e_my | e_mθz |
|---|---|---|---|---|---|---|---|---|---|
| e_f_bs_xy | SS↓ | SS↓ | | SS↓ | SS↓ | SS↓ | SS↓ | SS↓ | SS↓ |
| e_f_bm_y | St↓ SB↓ PE↓ | SS↓ | SS↓ | | | | SS↓ | SS↓ | |]]
local PAPER = {
  e_f_bs_xy = { e_x = "SS↓", e_y = "SS↓", e_z = "SS↓", e_thx = "SS↓", e_thy = "SS↓", e_mx = "SS↓", e_my = "SS↓", e_mthz = "SS↓" },
  e_f_bm_y = { e_x = "St↓ SB↓ PE↓", e_y = "SS↓", e_thz = "SS↓", e_mx = "SS↓", e_my = "SS↓" },
}
local have = pcall(stage.get, stage, "flatness.bs_xy")
if not have then
  return study.not_available(ctx, r, {
    setup = "The H-type template of this build has no flatness parameters.", trend = PAPER_MD,
    finding = { claim = "e_f_bs_x has little effect; e_f_bs_xy and e_f_bm_y matter much more.",
      reason = "This build cannot put flatness errors on the motion planes (templates/topology/htype.lua has no `flatness` parameter)." },
    figures = "None: nothing to simulate." })
end

-- random maps of chosen peak-to-valley, generated into the study's library (same shape and seed for each size)
local tols = ctx.quick and { 0, 1.0 } or { 0, 0.25, 0.5, 1.0 }
local files, names, tol_of = {}, {}, { flat = 0 }
for _, t in ipairs(tols) do
  if t > 0 then
    local n = ("s3_random_%gum"):format(t):gsub("%.", "p")
    files[n] = ("kind: flatness\nname: %s\nsource: \"S3 study: random map, PV %g um [E]\"\nmap: random\n"
      .. "tolerance: %g um\nlambda_min: 10 mm\nexponent: 2\nseed: 1\n"):format(n, t, t)
    names[#names + 1], tol_of[n] = n, t
  else
    names[#names + 1] = "flat"
  end
end
study.library(ctx, files)
local PLANES = { { "e_f_bs_xy", "flatness.bs_xy" }, { "e_f_bs_x", "flatness.bs_x" }, { "e_f_bm_y", "flatness.bm_y" } }
-- open loop, and the closed-loop variant (base on its isolators, the stage's servo) over the same maps
local top = names[#names]
local cnames = names
local set = {}
for _, p in ipairs(PLANES) do set[p[2]] = top end
local cset = { ["pads.model"] = "constant" }
for k, v in pairs(set) do cset[k] = v end
local function COST(v) return v == "flat" and 1 or 3 end -- cost hints: the mapped cases first
local groups, rows = {}, {}
for _, p in ipairs(PLANES) do
  rows[#rows + 1] = { name = p[1], path = p[2], values = names, direction = "decreasing",
                      value = function(c) return tol_of[c.values[p[2]]] end }
  study.add_loops(groups, rows[#rows], cnames, { cost = COST, closed_cost = COST })
end
local mvars = { { "nonlinear, all planes", set }, { "constant, all planes", cset } }
groups[#groups + 1] = { name = "models", variants = mvars, cost = 4, csv = "models.csv" }
if not ctx.quick then -- (quick mode: the closed-loop model pair runs in the full study only)
  groups[#groups + 1] = { name = "closed models", variants = mvars, set = study.CLOSED, cost = 4, suffix = ", closed loop",
    csv = "closed_models.csv" }
end
-- each instance (study.INSTANCES): the same maps on its planes, its CSVs under its prefix
local runs = {}
for _, inst0 in ipairs(study.INSTANCES) do
  local inst = study.quick_open(ctx, inst0) -- (quick mode: htype_paper's closed loop in the full study only)
  local g, o = study.instance_groups(inst, groups, { series = true, tag = "samples",
    -- plain samples of the model pair, for the difference figure
    extract = function(run, _, case)
      if case.label == "nonlinear, all planes" or case.label == "constant, all planes" then
        return { samples = study.samples(run, study.signals(run), 4) }
      end
    end })
  local all = study.batch(ctx, ns.stage(inst.stage), g, o)
  local function tables(pre)
    if not all[pre .. rows[1].name] then return nil end
    local t_, res_ = study.trend_of(all, pre, rows, { groups = { "Sca", "Scw", "St", "PE", "SB", "SS" } })
    return t_, res_, all[pre .. "models"]
  end
  local run = { inst = inst }
  run.t, run.res, run.cmp = tables ""
  run.tc, run.resc, run.cmpc = tables "closed "
  study.write_trends(ctx, run.t, run.tc, inst.csv and ("_" .. inst.csv:gsub("_$", "")))
  runs[#runs + 1] = run
end
local ref = runs[1]

r:section "Setup"
r:para("Two stages (docs/STUDIES.md, \"Two instances\"): %s, base clamped, open loop, no floor vibration, "
  .. "scan–step–scan. Each plane alone gets a "
  .. "random flatness map (isotropic, PSD ∝ f⁻², 10 mm shortest wavelength, seed 1) scaled to a peak-to-valley of %s µm "
  .. "over its surface; the maps are the library kind `flatness`, generated into `library/` of this report. Then all "
  .. "three planes at %g µm with the nonlinear and the constant bearing model; the same maps on both stages (the "
  .. "planes are the same template's: the base's xy plane under AB_bb_v and AB_bs_v, its x guide under AB_bb_h, the "
  .. "beam's y faces under AB_bs_h).%s",
  study.instances_text(), table.concat(tols, ", "), tol_of[top], ctx.quick and " Quick mode: flat and one amplitude." or "")
r:para("Closed-loop variant (docs/STUDIES.md: every study also runs closed loop, keeping the isolators): the same maps "
  .. "with `base.mount = isolated` and each stage's servo, " .. study.servos_text() .. " (PID on the interferometer-measured x, y and θz, "
  .. "docs/SERVO.md), each plane over the same maps as open loop, and the nonlinear–constant pair with all three "
  .. "planes at %g µm%s.", tol_of[top], ctx.quick and " (quick mode: in the full study only)" or "")

local CUR -- the run (instance) being judged
local function findings(t, res, cmp, closed)
  local out = {}
-- the largest change of an SS peak from flat to the largest map, rise or fall (a map can lower a peak that the
-- stage's own motion sets: htype_paper's yaw), and its signal
local function growth(name)
  local w, ws = 0, "—"
  for _, s in ipairs(t.signals) do
    local a = study.value(res[name].cases[1].metrics, s, "SS", "maxabs") or 0
    local b = study.value(res[name].cases[#res[name].cases].metrics, s, "SS", "maxabs") or 0
    if math.abs(b - a) > w then w, ws = math.abs(b - a), s end
  end
  return w, ws
end
local gxy, sxy = growth "e_f_bs_xy"
local gx, sx = growth "e_f_bs_x"
local gy, sy = growth "e_f_bm_y"
local ratio = gx / math.max(gxy, gy, 1e-30)
out[#out + 1] = { paper = "§3.3.2", quote = "e_{f_bs_x} has little effect on the dynamic errors [...] e_{f_bs_xy} and "
    .. "e_{f_bm_y} have much greater effects on system errors than e_{f_bs_x}.",
  checks = { { ("largest change of an SS peak from flat to %g µm PV: e_f_bs_x / the larger of e_f_bs_xy and e_f_bm_y")
      :format(tol_of[top]), ratio, "<", 0.3, fmt = "pct",
    at = ("e_f_bs_xy %s (%s), e_f_bs_x %s (%s), e_f_bm_y %s (%s)"):format(study.fmt(gxy, sxy), study.label(sxy),
      study.fmt(gx, sx), study.label(sx), study.fmt(gy, sy), study.label(sy)) } },
  reason = ratio < 0.3 and "The x guide carries only the carrier's AB_bb_h pads; the "
        .. "flexure hinge frees the yaw, and the beam reaches the slider only through AB_bs_h." or ("Where our model "
        .. "disagrees: in `" .. CUR.inst.stage .. "` (as in every stage of the template) the AB_bb_h carrier is the beam's only guide in y, and the flexure "
        .. "frees the yaw hinge but passes y translation (1e8 N/m). The x guide's waviness therefore moves the beam's "
        .. "end in y as the beam scans, yawing the whole beam (open loop, nothing else holds its yaw), and the "
        .. "slider follows the beam's yaw through AB_bs_h: the θz and the measurement errors change. The paper's "
        .. "isolation needs a beam whose yaw is held by its drive (closed loop) or by a second guide.") }
local Q2 = "The difference between the maximum dynamic errors of the nonlinear stiffness and constant stiffness models is "
  .. "about 0.01–1.1 μm/μrad."
if not cmp then
  out[#out + 1] = { paper = "§3.3.2", quote = Q2, na = "quick mode runs this comparison in the full study only" }
  return out, { gxy = gxy, gx = gx, gy = gy }
end
local dmax, dsig = study.largest_difference(cmp.cases[1], cmp.cases[2], t.signals, { "Sca", "Scw", "St", "PE", "SS" })
dsig = dsig or "e_x"
local lbl = ("largest |nonlinear − constant| of a phase peak, all three planes at %g µm PV"):format(tol_of[top])
out[#out + 1] = { paper = "§3.3.2", quote = Q2,
  checks = { { lbl, dmax, ">=", 1e-8, fmt = "len", at = study.label(dsig) }, { lbl, dmax, "<=", 2e-6, fmt = "len" } },
  partly = {},
  reason = "The paper's range with a margin at its top (1.1 → 2 µm or µrad; lengths and angles in the same numbers, "
    .. "as the paper counts them). The maps move every gap away from its rated value, where the two models part."
    .. (dmax > 2e-6 and (" Here the largest difference (%s) is above that range. A likely reason (not isolated "
      .. "here): the flat stage's own %s peak in the SS phase is already %s, so its gaps move far from their rated "
      .. "values under the scan's own forces, where the two models part most."):format(study.label(dsig),
        study.label(dsig), study.fmt(study.value(res.e_f_bs_xy.cases[1].metrics, dsig, "SS", "maxabs"), dsig)) or "") }
  return out, { gxy = gxy, gx = gx, gy = gy, dmax = dmax, dsig = dsig }
end
-- the findings of each instance, open and closed loop (judged when printed; the summary judges them by their rules)
for _, run in ipairs(runs) do
  CUR = run
  run.open_f, run.on = findings(run.t, run.res, run.cmp, false)
  if run.tc then run.closed_f, run.cn = findings(run.tc, run.resc, run.cmpc, true) end
  run.tot = select(2, study.compare_trends(run.t, PAPER))
  run.ctot = run.tc and select(2, study.compare_trends(run.tc, PAPER))
end
local on, cn -- the numbers of the run being printed, for the closed-loop lines
local CL_WHY = {
  function(f, o)
    local r0 = on.gx / math.max(on.gxy, on.gy, 1e-30)
    local r1 = cn.gx / math.max(cn.gxy, cn.gy, 1e-30)
    return ("The x guide's change relative to the larger of the other two: %.2f open loop, %.2f closed loop. %s"):format(r0, r1,
      r1 < r0 and "The servo holds the beam's yaw (θz loop on the two x motors), which open loop nothing held: the "
        .. "x guide's waviness, which yawed the whole beam, is now corrected by the drive, and what reaches the slider "
        .. "is what the " .. study.servo_bw(CUR.inst, "thz") .. " yaw loop leaves." or "The yaw loop does not take out the x guide's path here.")
  end,
  function(f, o)
    if not cn.dmax then return "" end
    return ("Open loop the largest difference was %s, closed loop %s: the bearing model acts in the pads' guided "
      .. "directions, which the servo does not control."):format(study.fmt(on.dmax, on.dsig) .. " (" .. study.label(on.dsig) .. ")",
      study.fmt(cn.dmax, cn.dsig) .. " (" .. study.label(cn.dsig) .. ")")
  end,
}
r:section "Summary"
study.summary(r, runs, "Table 4")

r:section "Trend table"
study.instance_trends(r, runs, "flatness", PAPER_MD, PAPER)

r:section "Findings"
for _, run in ipairs(runs) do
  CUR, on, cn = run, run.on, run.cn
  r:subsection(("`%s`"):format(run.inst.stage))
  for _, f in ipairs(run.open_f) do f.result = r:finding(f) end
  local tot = run.tot
  r:para("Table 4 overall: %d of the paper's %d arrows reproduced, %d opposite, %d without substantial effect here, %d only here.",
    tot.agree, tot.paper, tot.opposite, tot.missed, tot.extra)
  r:subsection(("`%s`, closed loop"):format(run.inst.stage))
  if run.tc then
    local ctot, cdiff = run.ctot, run.cdiff
    r:para("Each of the paper's findings judged by the same rule on the closed-loop runs (base isolated, `" .. run.inst.servo .. "`). "
      .. "Table 4 closed loop: %d of the paper's %d arrows agree (open loop %d), %d opposite, %d without effect; of the "
      .. "cells with an arrow in either loop %d keep their symbol, %d change.", ctot.agree, ctot.paper, tot.agree,
      ctot.opposite, ctot.missed, cdiff.same, cdiff.changed)
    study.closed_findings(r, run.open_f, run.closed_f, CL_WHY)
  else
    study.closed_not_run(r, run.inst)
  end
end

r:section "Figures"
local t, res, cmp, resc = ref.t, ref.res, ref.cmp, ref.resc
-- the flat case and each plane at the largest map, of one sweep's results
local function planes(rs)
  local out = { rs.e_f_bs_xy.cases[1] }
  out[1].label = "flat"
  for _, p in ipairs(PLANES) do
    local c = rs[p[1]].cases[#rs[p[1]].cases]
    c.label = p[1] .. (" %g µm"):format(tol_of[top])
    out[#out + 1] = c
  end
  return out
end
local items = planes(res)
study.figure(ctx, r, plot.time_history, items, "fig17_planes.png", { title = "S3: flatness error on each plane (Fig. 17)" },
  "Error time histories with each plane's flatness error alone.")
study.figure(ctx, r, plot.time_history, cmp.cases, "fig17_models.png", { title = "S3: nonlinear vs constant, all planes" },
  "Nonlinear against constant bearing models with all three planes flat-errored.")
study.figure(ctx, r, plot.difference, cmp.cases, "fig17_models_difference.png",
  { title = "S3: nonlinear − constant bearing model, all planes, each error" },
  "The difference of the two models' errors with all three planes flat-errored, sample by sample (2.5 kHz).")
local pitems = planes(runs[2].res)
study.figure(ctx, r, plot.time_history, pitems, "paper_fig17_planes.png",
  { title = "S3 htype_paper: flatness error on each plane (Fig. 17)" },
  "`htype_paper`: the same maps on the paper-faithful stage.")

local citems = planes(resc)
study.figure(ctx, r, plot.time_history, citems, "fig17_planes_closed.png",
  { title = "S3 closed loop (isolated base, servo_150hz): flatness error on each plane" },
  "Closed loop: error time histories with each plane's flatness error alone.")

r:section "Data"
r:para "- `htype_reference`: `trend.csv`, `trend_closed.csv`; `sweeps/flatness.*.csv`, `sweeps/closed_flatness.*.csv`, `sweeps/models.csv` and (full mode) `sweeps/closed_models.csv`: every metric of every case, open and closed loop."
r:para "- `htype_paper`: `trend_paper.csv`; `sweeps/paper_flatness.*.csv`, `sweeps/paper_models.csv`: every metric of every case, open loop."
r:para "- `library/`: the maps used (on both stages)."
study.finish(ctx, r)
