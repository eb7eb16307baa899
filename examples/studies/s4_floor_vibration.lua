-- S4 (docs/STUDIES.md; paper §3.4, Fig. 18): foundation vibration — white-noise
-- floor excitation of several amplitudes, with flatness errors on all three
-- planes, nonlinear and constant bearings. The main variant is the paper's
-- stage: the base on its isolators, closed loop (each stage's servo). The
-- clamped base open loop stays as the record (open loop on isolators the
-- base's own drift swamps the errors; that run is kept once, full mode).
--   nanostage study S4 [--quick] [-o DIR]
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"
local trend = require "nanostage.trend"

local ns = require "nanostage"
local ctx, stage = study.context("S4", "htype_reference")
local r = report.new "S4 Foundation vibrations (paper §3.4, Fig. 18)"
if not pcall(stage.get, stage, "environment") then
  return study.not_available(ctx, r, {
    setup = "The H-type template of this build has no floor-vibration parameter.", trend = "Not computed.",
    finding = { claim = "The errors grow with the vibration amplitude.",
      reason = "This build cannot excite the ground (templates/topology/htype.lua has no `environment` parameter)." } })
end

-- white displacement noise 1-80 Hz of chosen RMS in x, y, z (the full study: the generator's default 400
-- frequencies per direction; quick mode 100, the sum is evaluated in every right-hand side), and 0.5 um random
-- maps on every plane
local amps = ctx.quick and { 0, 0.03 } or { 0, 0.03, 0.1 }
local NFREQ = ctx.quick and 100 or 400
local files, envs, amp_of = {
  s4_planes = "kind: flatness\nname: s4_planes\nsource: \"S4 study [E]\"\nmap: random\ntolerance: 0.5 um\n"
    .. "lambda_min: 10 mm\nexponent: 2\nseed: 1\n",
}, {}, { quiet = 0 }
for _, a in ipairs(amps) do
  if a > 0 then
    local n = ("s4_white_%gum"):format(a):gsub("%.", "p")
    files[n] = ("kind: environment\nname: %s\nsource: \"S4 study: white displacement noise [E]\"\nvibration:\n"
      .. "  preset: custom\n  quantity: displacement\n  shape: white\n  band: [1 Hz, 80 Hz]\n"
      .. "  rms: {x: %g um, y: %g um, z: %g um}\n  n: %d\n  seed: 1\n"):format(n, a, a, a, NFREQ)
    envs[#envs + 1], amp_of[n] = n, a
  else
    envs[#envs + 1] = "quiet"
  end
end
study.library(ctx, files)
local PLANES = { "flatness.bs_xy", "flatness.bs_x", "flatness.bm_y" }
local top = envs[#envs]
local iso_set = { { "base.mount", "isolated" } }
local function VIB(v) return v == "quiet" and 2 or 5 end -- cost hints: the vibrating cases first
local cst_set = { { "pads.model", "constant" } }
local groups = {
  -- the main variant: closed loop, base on its isolators (the stage's servo), every amplitude
  { name = "closed", path = "environment", values = envs, set = study.CLOSED, cost = VIB,
    suffix = ", closed loop", csv = "closed_nonlinear.csv" },
  -- the record: open loop, base clamped to the vibrating floor
  { name = "nonlinear", path = "environment", values = envs, cost = VIB, csv = "nonlinear.csv" },
}
if not ctx.quick then
  -- the finding compares the models without and with the largest amplitude: those two cases, each loop
  groups[#groups + 1] = { name = "closed constant", path = "environment", values = { "quiet", top }, set = cst_set,
    closed = true, cost = VIB, suffix = ", constant, closed loop", csv = "closed_constant.csv" }
  groups[#groups + 1] = { name = "constant", path = "environment", values = { "quiet", top }, set = cst_set, cost = VIB,
    suffix = ", constant", csv = "constant.csv" }
  -- the isolated base open loop, for the record (its drift does not need the vibration to show)
  groups[#groups + 1] = { name = "isolated", path = "environment", values = { "quiet" }, set = iso_set, cost = VIB,
    suffix = ", isolated", csv = "isolated.csv" }
end
local STD = { Sca = "std", Scw = "std", St = "std", PE = "std", SS = "std" }
local function trend_of(res)
  return trend.table({ cases = res.cases }, { { name = "amplitude", path = "environment", direction = "increasing",
    value = function(c) return amp_of[c.values.environment] end } }, { groups = { "Sca", "Scw", "St", "PE", "SS" }, stat = STD })
end
-- each instance (study.INSTANCES) with the same maps on its planes and the same floor; the isolated open-loop
-- record runs on the reference only (it records what the open-loop isolated base does, which needs one stage)
local runs = {}
for _, inst in ipairs(study.INSTANCES) do
  local st = ns.stage(inst.stage)
  for _, p in ipairs(PLANES) do st:set(p, "s4_planes") end
  local g = {}
  for _, grp in ipairs(groups) do
    if not (inst.csv and grp.name == "isolated") then g[#g + 1] = grp end
  end
  g = study.instance_groups(inst, g)
  -- (plain samples of every case, for the difference figures: an amplitude minus no vibration)
  local all = study.batch(ctx, st, g, { series = true, csv = inst.csv and (inst.csv .. "all.csv") or nil,
    tag = "samples", extract = function(run) return { samples = study.samples(run, study.signals(run), 4) } end })
  local run = { inst = inst, nl = all.nonlinear, cl = all.constant, iso = all.isolated, nlc = all.closed,
                clc = all["closed constant"] }
  run.t = trend_of(run.nl)
  run.tc = run.nlc and trend_of(run.nlc)
  study.write_trends(ctx, run.t, run.tc, inst.csv and ("_" .. inst.csv:gsub("_$", "")))
  runs[#runs + 1] = run
end
local ref = runs[1]
local iso = ref.iso

r:section "Setup"
r:para("Two stages (docs/STUDIES.md, \"Two instances\"): %s, scan–step–scan, 0.5 µm PV random flatness maps on all "
  .. "three planes, white floor displacement noise 1–80 Hz of %s µm RMS in x, y and z (environments generated into "
  .. "`library/`; %d seeded spectral components per direction%s), nonlinear and constant bearing models.%s",
  study.instances_text(), table.concat(amps, ", "), NFREQ,
  ctx.quick and "; the full study has the generator's 400" or ", the generator's default",
  ctx.quick and " Quick mode: no vibration and one amplitude; the nonlinear–constant pairs in the full study only." or "")
r:para("**Main variant: the paper's stage, on its isolators, closed loop** (paper §3.4; docs/STUDIES.md: the "
  .. "closed-loop variants keep the isolators): `base.mount = isolated` and each stage's servo, %s (PID on the "
  .. "interferometer-measured x, y and θz), every amplitude, both bearing models. The floor no longer moves the "
  .. "base rigidly. It acts through the 1.5 Hz isolators, which pass floor motion below about 1.5 Hz and "
  .. "attenuate it above roughly as (1.5 Hz/f)² — over the 1–80 Hz white band almost all of it; the base then "
  .. "moves under the floor's residual and, far more, under the stage's own reactions. The interferometers sit on "
  .. "the base, so the servo holds the slider to the base; the errors, measured in the metrology frame on the base, "
  .. "see the floor only through what the isolators pass and the loop does not reject.", study.servos_text())
r:para("**The record: base clamped to the vibrating floor, open loop**, the same amplitudes and models. Open loop "
  .. "the isolated base rocks and drifts under the scan's reactions by far more than any studied effect (%s), so "
  .. "the open-loop runs clamp the base, where the floor moves the base and the interferometers with it; the "
  .. "isolated open-loop case is reported for the record (on `htype_reference`).",
  iso and ("largest |e_x| " .. study.fmt(iso.cases[1].metrics.e_x.AL.maxabs, "e_x") .. " without vibration")
    or "about 0.8 mm of e_x, see the full mode")
local PEAKS = { "Sca", "Scw", "St", "PE" } -- the phases whose peaks the model comparisons read
local Q3
local CUR -- the run (instance) being judged
local function findings(nl, cl, t, closed)
local out = {}
local first, last = nl.cases[1].metrics, nl.cases[#nl.cases].metrics
local sym_up, n = 0, 0
for _, s in ipairs(t.signals) do
  n = n + 1
  local c = t.rows[1].cells[s]
  if c.SS.symbol:match "↑" or c.PE.symbol:match "↑" or c.Scw.symbol:match "↑" then sym_up = sym_up + 1 end
end
out[#out + 1] = { paper = "§3.4.2", quote = "The motion errors increase as the vibration amplitudes increase.",
  checks = { { "share of the signals whose Scw, PE or SS peak rises with the amplitude (trend ↑)", sym_up / n, ">=", 0.5,
    fmt = "pct", at = ("%d of %d"):format(sym_up, n) } },
  partly = { { "such signals", sym_up, ">=", 1, fmt = "count" } },
  reason = ("From no vibration to %g µm RMS the PE std of e_x goes %s → %s, of e_y %s → %s, of e_z %s → %s.")
    :format(amps[#amps], study.fmt(first.e_x.PE.std, "e_x"), study.fmt(last.e_x.PE.std, "e_x"),
      study.fmt(first.e_y.PE.std, "e_y"), study.fmt(last.e_y.PE.std, "e_y"), study.fmt(first.e_z.PE.std, "e_z"),
      study.fmt(last.e_z.PE.std, "e_z")) }
-- rises of the SS std from no vibration to the largest amplitude; below 0.01 nm (nrad), the convergence limit, none
local function rise(s)
  local x = (last[s].SS.std or 0) - (first[s].SS.std or 0)
  return x > 1e-11 and x or 0
end
local function ratio(a, b) return a <= 0 and 0 or (b > 0 and a / b or math.huge) end
local ctrl = math.max(rise "e_x", rise "e_y")
-- how a test recomputes a rise from the sweep's CSV (nanostage.rule, from = {"rise", ...})
local csv = "sweeps/" .. (CUR.inst.csv or "") .. (closed and "closed_" or "") .. "nonlinear.csv"
local function from(signals)
  return { "rise", csv, nl.cases[1].label, nl.cases[#nl.cases].label, signals, "SS", "std" }
end
local guided = 0
for _, s in ipairs { "e_z", "e_thx", "e_thy" } do
  local base = first[s].SS.std or 0
  guided = math.max(guided, base > 1e-11 and rise(s) / base or (rise(s) > 0 and math.huge or 0))
end
out[#out + 1] = { paper = "§3.4.2", quote = "The disturbances in x, y, and Rz directions caused by foundation vibrations "
    .. "cause the open-loop motion control to fail. [...] Compared with the flatness errors on motion planes, foundation "
    .. "vibrations have fewer effects on the motion errors in z, Rx, and Ry directions.",
  claim = "x, y and θz are disturbed most by the floor; z, θx and θy less by the floor than by the flatness errors.",
  -- "disturbed" needs a rise of at least 1 nm (1 nrad): a hundred times the round-off floor
  checks = {
    { "rise of the SS std: the larger of e_x, e_y", ctrl, ">=", 1e-9, fmt = "len", from = from { "e_x", "e_y" } },
    { "rise of the SS std: the larger of e_x, e_y / e_z", ratio(ctrl, rise "e_z"), ">=", 2, fmt = "ratio",
      at = ("%s against %s"):format(study.fmt(ctrl, "e_x"), study.fmt(rise "e_z", "e_z")) },
    { "rise of the SS std of e_θz", rise "e_thz", ">=", 1e-9, fmt = "ang", from = from { "e_thz" } },
    { "rise of the SS std: e_θz / the larger of e_θx, e_θy", ratio(rise "e_thz", math.max(rise "e_thx", rise "e_thy")),
      ">=", 2, fmt = "ratio", at = ("%s against %s"):format(study.fmt(rise "e_thz", "e_thz"),
        study.fmt(math.max(rise "e_thx", rise "e_thy"), "e_thx")) },
    { "largest rise from the floor / the SS std with the flatness maps alone, over e_z, e_θx, e_θy", guided, "<", 1,
      fmt = "ratio" },
  },
  reason = ("Rise of the SS std from no vibration to %g µm: e_x %s, e_y %s, e_θz %s against e_z %s, e_θx %s, e_θy %s. "
    .. (closed and ("Closed loop the servo holds x, y and θz to the interferometers on the base and the isolators "
      .. "filter the floor: what reaches the errors is what the isolators pass and the loop does not reject, in "
      .. "the controlled directions, and in the guided ones what the pads pass from the rocking base. ")
      or ("The motion axes have no elastic restraint, so the floor's motion, which the clamped base follows, is not "
      .. "followed by the slider, which only its feed-forward drives; in the guided directions the pads (tens of "
      .. "N/µm) tie the slider to the base. "))
    .. "The floor noise here is translational (no ground rotation), so θz sees it "
    .. "only through a coupling of x and y into yaw" .. (CUR.inst.csv
      and (", weak in `" .. CUR.inst.stage .. "` too: its offsets from the symmetric layout are heights (the drive points, "
        .. "AB_bs_h below the CoMs), which turn x and y forces into pitch and roll; a yaw coupling needs an offset in the "
        .. "x-y plane (Δx_Fy, Δx_bsh), which this stage, like the reference, does not have nominally.")
      or ", which the symmetric instance does not have."))
    :format(amps[#amps], study.fmt(rise "e_x", "e_x"), study.fmt(rise "e_y", "e_y"), study.fmt(rise "e_thz", "e_thz"),
      study.fmt(rise "e_z", "e_z"), study.fmt(rise "e_thx", "e_thx"), study.fmt(rise "e_thy", "e_thy")) }
local function gap(a, b) return (study.largest_difference(a, b, t.signals, PEAKS)) end
Q3 = "The difference between the maximum dynamic errors of the nonlinear stiffness and constant stiffness models is "
  .. "increased to 0.05–1.6 μm/μrad."
if cl then
  local d0, d1 = gap(nl.cases[1], cl.cases[1]), gap(nl.cases[#nl.cases], cl.cases[#cl.cases])
  out[#out + 1] = { paper = "§3.4.2", quote = Q3, claim = "The nonlinear–constant difference grows with the vibration.",
    checks = { { ("largest |nonlinear − constant| of a phase peak at %g µm RMS / without vibration"):format(amps[#amps]),
      d0 > 0 and d1 / d0 or 0, ">=", 1.1, fmt = "ratio", at = ("%.4g against %.4g nm/nrad"):format(d1 * 1e9, d0 * 1e9) } },
    reason = d1 > 1.1 * d0 and "The floor's motion moves the gaps further from their rated values, where the models part."
      or ("Floor noise of this size moves the gaps by far less than the scan's own forces do (AB_bs_h), so it does "
        .. "not widen the difference; the paper's amplitudes are not given.") }
end
return out, { first = first, last = last, d0 = cl and gap(nl.cases[1], cl.cases[1]), d1 = cl and gap(nl.cases[#nl.cases], cl.cases[#cl.cases]) }
end
-- the findings of each instance, open and closed loop
for _, run in ipairs(runs) do
  CUR = run
  run.open_f, run.on = findings(run.nl, run.cl, run.t, false)
  if run.nlc then run.closed_f, run.cn = findings(run.nlc, run.clc, run.tc, true) end
end
local function d(m0, m1, s) return study.fmt(m1[s].PE.std - m0[s].PE.std, s) end
local on, cn -- the numbers of the run being printed
local CL_WHY = {
  function(f, o)
    return ("Rise of the PE std from no vibration to %g µm RMS, open loop (clamped) against closed loop (isolated): e_x "
      .. "%s against %s, e_y %s against %s. The isolators attenuate the 1–80 Hz floor motion before it reaches the "
      .. "base and the interferometers, and what reaches it the servo rejects below its bandwidth; the errors are "
      .. "then set by the stage's own reactions on the isolated base, the same with and without floor noise.")
      :format(amps[#amps], d(on.first, on.last, "e_x"), d(cn.first, cn.last, "e_x"), d(on.first, on.last, "e_y"),
        d(cn.first, cn.last, "e_y"))
  end,
  nil, -- (the second and third findings' reasons are their own)
}
r:section "Summary"
r:para "S4's main variant is the closed loop on the isolators (the stage the paper's §3.4 studies); the open loop on the clamped base is the record."
study.summary(r, runs, nil)

r:section "Trend table"
r:para "The paper prints no table for S4; the computed trends as the amplitude increases, read from each phase's standard deviation (the vibration, not the scan's peaks); the main variant is each stage's closed-loop subsection:"
study.instance_trends(r, runs, "floor vibration", nil, nil, {
  open = function(run) r:raw(trend.markdown(run.t, "floor vibration")) end,
  note = function(run) return ("base on its isolators, `%s`; no vibration against the largest amplitude"):format(run.inst.servo) end })

r:section "Findings"
for _, run in ipairs(runs) do
  CUR, on, cn = run, run.on, run.cn
  r:subsection(("`%s`"):format(run.inst.stage))
  r:para "The record: open loop, base clamped to the vibrating floor."
  for _, f in ipairs(run.open_f) do f.result = r:finding(f) end
  if not run.cl then r:para "Quick mode: the nonlinear–constant comparison runs in the full study only." end
  if run.iso then
  local q = iso.cases[1].metrics
  r:para("For the record, open loop on the isolators without floor vibration: PE std of e_x %s, SS peak of e_x %s, "
    .. "largest |e_x| %s — the open-loop base's own motion (docs/STUDIES.md, \"The reference stage\") dominates, with or "
    .. "without the floor; the closed-loop variant below runs on the isolators.",
    study.fmt(q.e_x.PE.std, "e_x"), study.fmt(q.e_x.SS.maxabs, "e_x"), study.fmt(q.e_x.AL.maxabs, "e_x"))
  end
  r:subsection(("`%s`, closed loop"):format(run.inst.stage))
  if not run.closed_f then
    study.closed_not_run(r, run.inst)
    goto next
  end
  r:para("The main variant: each of the paper's findings judged by the same rule on the closed-loop runs (base on "
    .. "its isolators, `%s`; the floor acts through the isolators). Of the trend cells with an arrow in either loop "
    .. "%d keep their symbol, %d change.", run.inst.servo, run.cdiff.same, run.cdiff.changed)
  study.closed_findings(r, run.open_f, run.closed_f, CL_WHY)
  if not run.clc then r:para "Quick mode: the nonlinear–constant comparison runs in the full study only." end
  ::next::
end

r:section "Figures"
local nl, nlc = ref.nl, ref.nlc
local function rms(c) return ("%g µm RMS"):format(amp_of[c.values.environment]) end
-- the main variant first: closed loop on the isolators
local citems = study.pick(nlc.cases, nil, rms)
study.figure(ctx, r, plot.time_history, citems, "fig18_vibration_closed.png",
  { title = ("S4 closed loop (isolated base, %s): floor vibration (Fig. 18)"):format(ref.inst.servo) },
  "The main variant, closed loop on the isolators: error time histories for each floor-vibration amplitude.")
study.figure(ctx, r, plot.time_history, citems, "fig18_vibration_closed_settle.png",
  { title = "S4 closed loop: the settle window after the step", xlim = study.settle_xlim(citems[1]) },
  "Closed loop: zoom on the 0.5 s settle window, the positioning errors at their own scale.")
study.figure(ctx, r, plot.difference, { citems[#citems], citems[1] }, "fig18_vibration_closed_difference.png",
  { title = ("S4 closed loop: %g µm RMS − no vibration, each error"):format(amps[#amps]) },
  "Closed loop: the largest amplitude's errors minus those without vibration, sample by sample (2.5 kHz): what "
    .. "the floor adds through the isolators and the loop (a panel whose difference stays below the 0.01 nm / "
    .. "0.01 nrad convergence floor says so).")
study.figure(ctx, r, plot.time_history, study.pick(runs[2].nlc.cases, nil, rms), "paper_fig18_vibration_closed.png",
  { title = ("S4 htype_paper closed loop (isolated base, %s): floor vibration"):format(runs[2].inst.servo) },
  "`htype_paper`, closed loop on the isolators: the same floor and maps on the paper-faithful stage.")
study.figure(ctx, r, plot.bars, nlc.cases, "bars_closed.png", { title = "S4 closed loop: phase maxima by amplitude",
  groups = { "Sca", "Scw", "St", "PE", "SS" } }, "Closed loop: largest |error| per phase by amplitude.")
-- the record: open loop, clamped base
local items = study.pick(nl.cases, nil, rms)
study.figure(ctx, r, plot.time_history, items, "fig18_vibration.png",
  { title = "S4 open loop (clamped base): floor vibration amplitudes" },
  "The record, open loop on the clamped base: error time histories for each amplitude (flatness errors on all planes).")
study.figure(ctx, r, plot.time_history, items, "fig18_vibration_settle.png",
  { title = "S4 open loop: the settle window after the step", xlim = study.settle_xlim(items[1]) },
  "Open loop: zoom on the 0.5 s settle window.")
study.figure(ctx, r, plot.difference, { items[#items], items[1] }, "fig18_vibration_difference.png",
  { title = ("S4 open loop: %g µm RMS − no vibration, each error"):format(amps[#amps]) },
  "Open loop: the largest amplitude's errors minus those without vibration, sample by sample (2.5 kHz).")
study.figure(ctx, r, plot.bars, nl.cases, "bars.png", { title = "S4 open loop: phase maxima by amplitude",
  groups = { "Sca", "Scw", "St", "PE", "SS" } }, "Open loop: largest |error| per phase by amplitude.")
study.figure(ctx, r, plot.time_history, study.pick(runs[2].nl.cases, nil, rms), "paper_fig18_vibration.png",
  { title = "S4 htype_paper open loop (clamped base): floor vibration" },
  "`htype_paper`, open loop on the clamped base.")

r:section "Data"
r:para("- `htype_reference`: `trend_closed.csv` (main), `trend.csv` (record); `sweeps/closed_nonlinear.csv`, %s"
  .. "`sweeps/nonlinear.csv`: every metric of every case.",
  ctx.quick and "" or "`sweeps/closed_constant.csv`, `sweeps/constant.csv`, `sweeps/isolated.csv`, ")
r:para("- `htype_paper`: `trend_paper_closed.csv` (main), `trend_paper.csv` (record); `sweeps/paper_closed_nonlinear.csv`, "
  .. "%s`sweeps/paper_nonlinear.csv`: every metric of every case (the isolated open-loop record is the reference's only).",
  ctx.quick and "" or "`sweeps/paper_closed_constant.csv`, `sweeps/paper_constant.csv`, ")
r:para "- `library/`: the environments and maps (the same on both stages)."
study.finish(ctx, r)
