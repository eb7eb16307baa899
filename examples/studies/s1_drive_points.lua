-- S1 (docs/STUDIES.md; paper §3.1, Fig. 8, Table 1): the positions of the
-- driving-force acting points. Sweeps Δz_Fx, Δx_Fy and Δz_Fy one at a time
-- on the H-type reference stage and on the paper-faithful one (htype_paper)
-- and computes Table 1 for each.
--   nanostage study S1 [--quick] [-o DIR]
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"
local rule = require "nanostage.rule"

local ctx = study.context "S1"
local ns = require "nanostage"
local mm = function(v) return ("%g mm"):format(v) end
local vals = ctx.quick and { 0, 10 } or { -20, -10, -5, 0, 5, 10, 20 }
local values = {}
for i, v in ipairs(vals) do values[i] = mm(v) end

-- the paper's Table 1 row of Δz_Fx is signed (the offset itself decreasing, "Δz_Fx ↓"), those of Δx_Fy and Δz_Fy
-- are magnitudes (|Δx_Fy|, |Δz_Fy|: the metric at ±v averaged)
local rows = {
  { name = "Δz_Fx", path = "drive.x.dz", values = values, direction = "decreasing" },
  { name = "|Δx_Fy|", path = "drive.y.dx", values = values },
  { name = "|Δz_Fy|", path = "drive.y.dz", values = values },
}
local PAPER_MD = [[
| offset ↓ | e_x | e_y | e_θz | e_z | e_θx | e_θy | e_mx | e_my | e_mθz |
|---|---|---|---|---|---|---|---|---|---|
| Δz_Fx | Sca↑ Scw↓ St↑ | Scw↓ | Sca↑ Scw↓ St↑ | Scw↓ | Scw↓ | Sca↑ Scw↓ St↑ | Sca↑ Scw↓ St↑ | Sca↑ St↑ | Sca↑ Scw↓ St↑ |
| \|Δx_Fy\| | PE↓ | (Δx_Fy↓) St↑ | St↓ | | | | St↓ | (Δx_Fy↓) St↑ | |
| \|Δz_Fy\| | | St↓ | | St↓ | St↓ | | | (Δz_Fy↓) St↓ | St↓ |]]
local PAPER = {
  ["Δz_Fx"] = { e_x = "Sca↑ Scw↓ St↑", e_y = "Scw↓", e_thz = "Sca↑ Scw↓ St↑", e_z = "Scw↓", e_thx = "Scw↓",
               e_thy = "Sca↑ Scw↓ St↑", e_mx = "Sca↑ Scw↓ St↑", e_my = "Sca↑ St↑", e_mthz = "Sca↑ Scw↓ St↑" },
  ["|Δx_Fy|"] = { e_x = "PE↓", e_y = "St↑", e_thz = "St↓", e_mx = "St↓", e_my = "St↑" },
  ["|Δz_Fy|"] = { e_y = "St↓", e_z = "St↓", e_thx = "St↓", e_my = "St↓", e_mthz = "St↓" },
}

-- the Abbe paths of the measurement errors, from the full series of each case
local function extract(run)
  return {
    mx = study.explain(run, "e_mx", { "e_thy", "e_thz" }),
    my = study.explain(run, "e_my", { "e_thx", "e_thz" }),
  }
end
-- the closed-loop variant: the same rows and values with the base on its isolators and the stage's servo on
local cvals = vals
local cvalues = values
-- each instance's sweeps (open and closed loop), CSVs under its prefix; the reference also runs the diagnostic
-- (the same offsets with AB_bs_h 20 mm above the beam's CoM height)
local runs = {}
for _, inst in ipairs(study.INSTANCES) do
  local groups = {}
  for _, row in ipairs(rows) do
    study.add_loops(groups, row, row.cvalues or cvalues, { csv = inst.csv, inst = inst })
    if inst.closed == false then groups[#groups] = nil end
  end
  if not inst.csv then
    groups[#groups + 1] = { name = "diag", variants = {
      { "bs_h.dz = 20 mm, Δz_Fx = 0", { ["bs_h.dz"] = "20 mm" } },
      { "bs_h.dz = 20 mm, Δz_Fx = 20 mm", { ["bs_h.dz"] = "20 mm", ["drive.x.dz"] = "20 mm" } } }, csv = "diag_bs_h_dz.csv" }
  end
  -- each instance's combined table of its own (sweeps/all.csv, sweeps/paper_all.csv)
  local all = study.batch(ctx, ns.stage(inst.stage), groups,
    { series = true, extract = extract, csv = inst.csv and (inst.csv .. "all.csv") or nil })
  local run = { inst = inst, all = all }
  run.t, run.res = study.trend_of(all, "", rows)
  if inst.closed ~= false then run.tc, run.resc = study.trend_of(all, "closed ", rows) end
  study.write_trends(ctx, run.t, run.tc, inst.csv and ("_" .. inst.csv:gsub("_$", "")))
  runs[#runs + 1] = run
end

local function pct(x) return ("%.0f %%"):format(100 * x) end
local CUR -- the run (instance) being judged
local function csv(closed, path) return (CUR.inst.csv or "") .. (closed and "closed_" or "") .. path .. ".csv" end
local F = {}
-- F1: Δz_Fx leaves Sca nearly unchanged but changes the working-phase oscillation
F[1] = function(tt, rr, closed)
  local a = study.spread_check("largest change of a slider error's Sca peak over the Δz_Fx sweep", rr["Δz_Fx"].cases,
    tt.signals, "Sca", "<", 0.10, csv(closed, "drive.x.dz"))
  local b = study.spread_check("largest change of a slider error's Scw peak over the Δz_Fx sweep", rr["Δz_Fx"].cases,
    tt.signals, "Scw", ">=", 0.10, csv(closed, "drive.x.dz"))
  local why
  if CUR.inst.csv then
    why = ("In %s the AB_bs_h pads run at the mid-height of the beam's guide faces, 15 mm below the beam's CoM (the "
      .. "y motor's track on its top) and 55 mm below the slider's (the micro-motion stage), and the x-moving part's "
      .. "CoM lies 16 mm above the beam's: the x motors' height sets the beam's pitch moment, and the pitch moves the "
      .. "guide faces at the pads' height, so it can reach the slider. "
      .. "Over the sweep the largest changes are %s in Scw (%s) and %s in Sca (%s)%s.")
      :format(CUR.inst.stage, pct(b[2]), b.at or "none", pct(a[2]), a.at or "none",
        closed and "; closed loop, base on its isolators" or "")
  elseif not closed then
    local all = CUR.all
    local dscw = study.spread_check("", all.diag.cases, tt.signals, "Scw", ">=", 0)
    local dsca = study.spread_check("", all.diag.cases, tt.signals, "Sca", ">=", 0)
    why = ("The x force's moment pitches the beam, but in the reference instance the AB_bs_h pads sit at the beam's "
      .. "CoM height (beam and slider CoMs both 60 mm above the guide plane, bs_h.dz = 0), so the beam's pitch "
      .. "moves the guide faces only to second order and does not reach the slider. Check: with AB_bs_h raised "
      .. "20 mm (bs_h.dz), Δz_Fx = 0 → 20 mm changes the slider errors by up to %s in Scw (%s) and %s in Sca (%s). "
      .. "The paper's finding depends on that height offset, which its stage has and ours does not.")
      :format(pct(dscw[2]), dscw.at, pct(dsca[2]), dsca.at)
  else
    why = (rule.holds(b) and ("Closed loop Δz_Fx changes %s in Scw, where open loop (clamped) it changed nothing: "
      .. "a guided direction, not the x, y and θz the servo holds. A likely path (not isolated here: the servo and "
      .. "the isolators come together): the x force's moment F_x·Δz_Fx, which the clamped base passed to the "
      .. "ground, now tilts the base on its 1.5 Hz isolators, and the slider's pose relative to the base moves in "
      .. "its guided directions. The paper's path, the beam's pitch reaching the slider through AB_bs_h, still does "
      .. "not appear (AB_bs_h sits at the beam's CoM height)."):format(b.at)
      or "The servo acts on x, y and θz only; the beam's pitch from Δz_Fx still does not reach the slider.")
  end
  return { paper = "§3.1.2", quote = "Δz_{Fx} has little inference on the dynamic errors during the accelerating and "
      .. "decelerating phases in the scanning movements. However, Δz_{Fx} affects the pose oscillation of the beam "
      .. "during the working phases in the scanning movements, consequently affecting the vibrations of the slider "
      .. "through AB_bs_h.",
    claim = "Δz_Fx leaves the slider's Sca errors nearly unchanged and changes its Scw errors.",
    checks = { a, b }, partly = { b }, reason = why, sca = a[2], scw = b[2] }
end
-- F2: Δx_Fy and Δz_Fy act on the stepping errors
F[2] = function(tt, rr, closed)
  local a = study.spread_check("largest change of an error's St peak over the Δx_Fy sweep", rr["|Δx_Fy|"].cases,
    tt.signals, "St", ">=", 0.50, csv(closed, "drive.y.dx"))
  local b = study.spread_check("largest change of an error's St peak over the Δz_Fy sweep", rr["|Δz_Fy|"].cases,
    tt.signals, "St", ">=", 0.50, csv(closed, "drive.y.dz"))
  return { paper = "§3.1.2", quote = "Δx_{Fy} and Δz_{Fy} have a significant influence on the dynamic errors during "
      .. "the stepping movement.",
    claim = "Δx_Fy and Δz_Fy each change some stepping-phase error by half or more.", checks = { a, b },
    reason = closed
      and ("Closed loop the step's errors no longer start from zero: the loop's tracking error of the step itself "
        .. "(the same in every case) is in every signal, so an offset's moment changes them by a smaller fraction; "
        .. "what stays large is the rotation each offset's moment drives directly: θz from Δx_Fy (the yaw loop has "
        .. "only " .. study.servo_bw(CUR.inst, "thz") .. ") and θx from Δz_Fy (not controlled).")
      or ("Δx_Fy puts the y force off the slider's CoM in x, a yaw moment F_y·Δx_Fy during the step (θz, then x "
        .. "through the Abbe arm); Δz_Fy gives a pitch moment about x (θx, z). " .. (CUR.inst.csv
          and "In htype_paper the y forcer sits 20 mm above the slider's CoM (its nominal Δz_Fy, kept while Δx_Fy "
            .. "is swept), so the step's y force already rolls the slider; each offset adds its own moment."
          or "In the reference stage, which is symmetric, y, θx and z errors in the step are numerically zero "
            .. "without the offset, so any offset is a large relative change.")), dx = a[2], dz = b[2] }
end
-- F3: the Abbe paths of the measurement errors
F[3] = function(tt, rr, closed)
  local case = rr["|Δx_Fy|"].cases[#rr["|Δx_Fy|"].cases]
  local e = case.extra or {}
  local quote = "The motion errors in R_x and R_z directions affect the measurement result errors in y direction [...]. "
    .. "Similarly, the measurement result error in x direction is affected by the motion errors in R_y and R_z directions."
  if not e.mx then
    return { paper = "§3.1.2", quote = quote, na = "this build's runs carry no e_mx/e_my (the stage has no interferometers)" }
  end
  -- the share of each rotation's path: RMS(coefficient × rotation) / RMS(measurement error), over the whole run
  local function share(fit, i, rot, target)
    local r_rot = study.value(case.metrics, rot, "AL", "rms") or 0
    local r_t = study.value(case.metrics, target, "AL", "rms") or 0
    return r_t > 0 and math.abs(fit.coef[i]) * r_rot / r_t or 0
  end
  local paths, present = { { e.my, 1, "e_thx", "e_my" }, { e.my, 2, "e_thz", "e_my" }, { e.mx, 1, "e_thy", "e_mx" },
                           { e.mx, 2, "e_thz", "e_mx" } }, 0
  local listed = {}
  for _, p in ipairs(paths) do
    local s = share(p[1], p[2], p[3], p[4])
    if s >= 0.05 then present = present + 1 end
    listed[#listed + 1] = ("%s→%s %s"):format(study.label(p[3]), study.label(p[4]), pct(s))
  end
  local checks = {
    { ("share of e_my explained by (e_θx, e_θz), case %s"):format(case.label), e.my.r2, ">=", 0.90, fmt = "pct1" },
    { ("share of e_mx explained by (e_θy, e_θz), case %s"):format(case.label), e.mx.r2, ">=", 0.90, fmt = "pct1" },
    { "number of the four paths (Rx→e_my, Rz→e_my, Ry→e_mx, Rz→e_mx) carrying ≥ 5 % of their error's RMS", present,
      ">=", 4, fmt = "count", at = table.concat(listed, ", ") },
  }
  return { paper = "§3.1.2", quote = quote, claim = "Each of the four rotation paths carries part of its measurement error.",
    checks = checks, r2 = e,
    reason = ("A least-squares fit without intercept of each measurement error on its two rotations over the whole run; "
      .. "a path's share is RMS(coefficient × rotation)/RMS(error). %s")
      :format(closed and ("Closed loop the servo drives the *measured* x and y to the reference, so e_mx ≈ −(the motion "
          .. "error the loop leaves) and the Abbe terms move into e_x and e_y: the measurement error becomes a motion "
          .. "error (docs/SERVO.md §8).")
        or ((CUR.inst.csv and "" or "In our symmetric instance the slider hardly pitches or rolls, so the Rz paths dominate; ") .. "what the "
          .. "rotations leave of e_mx is the rest of the measurement model (the interferometer's own geometry), not a "
          .. "rotation.")) }
end
-- F4: positioning errors after the step grow with the offsets (ideal-joint force assignment), x and y each
F[4] = function(tt, rr, closed)
  local pe = tt.rows[2].cells.e_x.PE.symbol
  local ey = study.spread_check("largest change of e_y's PE peak over the three offset sweeps", {}, { "e_y" }, "PE", ">=", 0.10)
  for _, name in ipairs { "Δz_Fx", "|Δx_Fy|", "|Δz_Fy|" } do
    local c = study.spread_check("", rr[name].cases, { "e_y" }, "PE", ">=", 0.10)
    if c[2] > ey[2] then ey[2], ey.at = c[2], name end
  end
  local _, ylo, yhi = study.spread(rr[ey.at or "|Δx_Fy|"].cases, "e_y", "PE")
  local _, lo, hi = study.spread(rr["|Δx_Fy|"].cases, "e_x", "PE", "std")
  return { paper = "§3.1.2", quote = "the positioning errors of the original model increase constantly in x and y "
      .. "directions because the driving force assignment module in the system dynamic accuracy model is designed based "
      .. "on the assumption that the joints in the mechanical system are ideal.",
    claim = "The settle-window positioning errors in x and in y grow with the drive offsets.",
    checks = { { "trend of e_x's PE peak as |Δx_Fy| decreases (Table 1 cell)", pe, "==", "↓", fmt = "name" }, ey },
    pe = pe,
    reason = ("e_x's PE std goes from %s to %s over the |Δx_Fy| sweep; e_y's PE peak goes from %s to %s over the %s "
      .. "sweep (changes of e_y below 0.01 nm count as none). %s")
      :format(study.fmt(lo, "e_x"), study.fmt(hi, "e_x"), study.fmt(ylo, "e_y"), study.fmt(yhi, "e_y"), ey.at or "|Δx_Fy|",
        closed
        and ("Closed loop the feedback corrects the slow part of what the ideal-joint feed-forward gets wrong (the x "
          .. "integrator removes the static part), and the settle-window std no longer starts from a few nm: the loop "
          .. "and the isolated base add their own. The off-CoM y force's yaw moment rings the slider's yaw and the "
          .. "beam's modes, which the " .. study.servo_bw(CUR.inst, "thz") .. " yaw loop cannot follow, and the x loop "
          .. "then follows the yawed reading.")
        or ("The feed-forward F = m·a pushes every body as if rigidly joined; an off-CoM acting point adds a moment "
          .. "that excites the slider's yaw and the beam's flexure-yaw mode, which ring on in the settle window (x). "
          .. (CUR.inst.csv and "" or ("In y only the y force's height Δz_Fy leaves an error after the step; Δx_Fy "
            .. "and Δz_Fx leave y at round-off in the symmetric reference stage.")))) }
end
-- the findings of each instance, open and closed loop, judged by their rules
local CMP = {
  function(o) return ("Open loop: %s in Sca, %s in Scw."):format(pct(o.sca), pct(o.scw)) end,
  function(o) return ("Open loop the largest St changes were %s (Δx_Fy) and %s (Δz_Fy)."):format(pct(o.dx), pct(o.dz)) end,
  function(o)
    return o.r2 and ("Open loop the same fits explained %.1f %% (e_my) and %.1f %% (e_mx)."):format(100 * o.r2.my.r2,
      100 * o.r2.mx.r2) or ""
  end,
  function(o) return ("Open loop the PE trend of e_x was %s."):format(o.pe) end,
}
for _, run in ipairs(runs) do
  CUR = run
  run.open_f, run.closed_f = {}, {}
  for i, f in ipairs(F) do
    run.open_f[i] = f(run.t, run.res, false)
    run.open_f[i].result = rule.verdict(run.open_f[i])
    if run.tc then
      local c = f(run.tc, run.resc, true)
      c.open, c.reason = run.open_f[i].result, c.reason .. " " .. CMP[i](run.open_f[i])
      c.result = rule.verdict(c)
      run.closed_f[i] = c
    end
  end
  if not run.tc then run.closed_f = nil end
  run.tot = select(2, study.compare_trends(run.t, PAPER))
  run.ctot = run.tc and select(2, study.compare_trends(run.tc, PAPER))
end

local ref = runs[1]
local r = report.new "S1 Positions of the driving-force acting points (paper §3.1, Fig. 8, Table 1)"
r:section "Setup"
r:para("Two stages (docs/STUDIES.md, \"Two instances\"): %s, base clamped, open loop, no flatness error, no floor "
  .. "vibration. The library's scan–step–scan (scan 100 mm at 250 mm/s, 9.81 m/s²; step 40 mm at 400 mm/s, 6.03 m/s²; "
  .. "0.5 s settle window). Each offset swept alone over %s mm%s on each stage; metrics in every phase of every error "
  .. "signal this build has (%s). MA/MSD use an 8 mm slit at the scan speed (%.0f ms). As in the paper's Table 1, "
  .. "the Δz_Fx row is signed (its trend read as Δz_Fx itself decreases, from +20 to −20 mm) and the Δx_Fy and Δz_Fy "
  .. "rows are magnitudes (|Δx_Fy|, |Δz_Fy| decreasing, the metric at ±v averaged).",
  study.instances_text(), table.concat(vals, ", "), ctx.quick and " (quick mode: two values)" or "",
  table.concat(ref.res["Δz_Fx"].cases[1].metrics._info.signals, ", "),
  1e3 * ref.res["Δz_Fx"].cases[1].metrics._info.window_s)
r:para("Closed-loop variant (docs/STUDIES.md: every study also runs closed loop, the base kept on its isolators): the same "
  .. "stages and offsets with `base.mount = isolated` (1.5 Hz isolators) and each stage's servo, " .. study.servos_text()
  .. " (PID on the interferometer-measured x, y and θz, added to the ideal-joint feed-forward), every offset over "
  .. "the same %s mm as open loop. The errors are still the motion errors of the operating point in the metrology "
  .. "frame (on the base).", table.concat(cvals, ", "))

r:section "Summary"
study.summary(r, runs, "Table 1")

r:section "Trend table"
study.instance_trends(r, runs, "offset", PAPER_MD, PAPER)

r:section "Findings"
for _, run in ipairs(runs) do
  r:subsection(("`%s`"):format(run.inst.stage))
  for _, f in ipairs(run.open_f) do r:finding(f) end
  local tot, ctot = run.tot, run.ctot
  r:para("Table 1 overall: %d of the paper's %d arrows have the same direction here, %d the opposite, %d show no "
    .. "substantial effect in our model; %d arrows appear only here.", tot.agree, tot.paper, tot.opposite, tot.missed,
    tot.extra)
  -- the signed row: how its arrows compare, and the likely reason where they do not agree
  local dz = study.compare_trends(run.t, PAPER)[1]
  local why
  if dz[4] + dz[3] == 0 then
    why = " No slider error changes with Δz_Fx here (finding 1: the beam's pitch does not reach the slider)."
  elseif dz[4] > 0 then
    -- which phases agree and which are opposite
    local by = { agree = {}, opposite = {} }
    for _, sg in ipairs(run.t.signals) do
      for g, want in pairs(study.parse_cell(PAPER["Δz_Fx"][sg])) do
        local got = run.t.rows[1].cells[sg][g].symbol:gsub("%*", "")
        local k = got == want and "agree" or ((got == "↑" or got == "↓") and "opposite" or nil)
        if k then by[k][g] = (by[k][g] or 0) + 1 end
      end
    end
    local function list(t)
      local out = {}
      for _, g in ipairs(study.groups) do if t[g] then out[#out + 1] = ("%s %d"):format(g, t[g]) end end
      return #out > 0 and table.concat(out, ", ") or "none"
    end
    why = (" By phase: agreeing %s; opposite %s. Where they are opposite, the paper's errors rise as Δz_Fx "
      .. "decreases and ours fall. Why the sign differs is not isolated here: the x force's moment pitches the beam, "
      .. "whose pitch reaches the slider through AB_bs_h (%.0f mm below the slider's CoM in `%s`), and the slider also "
      .. "pitches about those pads under its own inertia; whether the two add or offset, and so the sign of the trend, "
      .. "depends on the heights of the pads and the CoMs, which the paper does not print.")
      :format(list(by.agree), list(by.opposite), -1e3 * ns.stage(run.inst.stage):get "bs_h.dz", run.inst.stage)
  end
  r:para("The signed Δz_Fx row alone (the paper's arrows read as Δz_Fx decreases, from +20 to −20 mm): %d of its %d arrows "
    .. "agree, %d are opposite, %d show no substantial effect.%s", dz[3], dz[2], dz[4], dz[5], why or "")
  r:subsection(("`%s`, closed loop"):format(run.inst.stage))
  if not run.closed_f then
    study.closed_not_run(r, run.inst)
    goto next
  end
  r:para("Each of the paper's findings judged by the same rule on the closed-loop sweeps (base isolated, `" .. run.inst.servo .. "`). "
    .. "Table 1 closed loop: %d of the paper's %d arrows agree (open loop %d), %d opposite, %d without effect; %d of "
    .. "the cells with an arrow in either loop keep their symbol, %d change.", ctot.agree, ctot.paper, tot.agree,
    ctot.opposite, ctot.missed, run.cdiff.same, run.cdiff.changed)
  for _, f in ipairs(run.closed_f) do r:closed_finding(f) end
  ::next::
end

r:section "Figures"
local res, resc = ref.res, ref.resc
local function positive(path) return function(c) return c.si[path] >= 0 end end
-- (Δz_Fx is signed, as its Table 1 row: both ends and 0, three curves a legend holds; the magnitude rows v ≥ 0)
local function ends_and_zero(c) return c.si["drive.x.dz"] == 0 or math.abs(c.si["drive.x.dz"]) >= math.abs(vals[#vals]) * 1e-3 - 1e-12 end
local cases = study.pick(res["Δz_Fx"].cases, ends_and_zero)
study.figure(ctx, r, plot.time_history, cases, "fig8_dz_fx.png", { title = "S1: error time histories, Δz_Fx (Fig. 8 layout)" },
  "`htype_reference`: error time histories for Δz_Fx at both ends of the sweep and 0, phases shaded (Sca, Scw, St, PE).")
cases = study.pick(runs[2].res["Δz_Fx"].cases, ends_and_zero)
study.figure(ctx, r, plot.time_history, cases, "paper_fig8_dz_fx.png",
  { title = "S1 htype_paper: error time histories, Δz_Fx (Fig. 8 layout)" },
  "`htype_paper`: the same Δz_Fx sweep on the paper-faithful stage.")
cases = study.pick(res["|Δx_Fy|"].cases, positive "drive.y.dx")
study.figure(ctx, r, plot.time_history, cases, "fig8_dx_fy.png", { title = "S1: error time histories, Δx_Fy" },
  "`htype_reference`: error time histories for Δx_Fy ≥ 0.")
study.figure(ctx, r, plot.time_history, cases, "fig8_dx_fy_settle.png",
  { title = "S1: the settle window after the step, Δx_Fy", xlim = study.settle_xlim(cases[1]) },
  "Zoom on the 0.5 s settle window: the positioning errors at their own scale.")
study.figure(ctx, r, plot.bars, cases, "bars_dx_fy.png", { title = "S1: phase maxima across Δx_Fy" },
  "Largest |error| per phase across Δx_Fy (PE0: the settle window with the static value removed).")

cases = study.pick(resc["|Δx_Fy|"].cases, positive "drive.y.dx", function(c) return (c.label:gsub(", closed loop", "")) end)
study.figure(ctx, r, plot.time_history, cases, "fig8_dx_fy_closed.png",
  { title = "S1 closed loop (isolated base, servo_150hz): error time histories, Δx_Fy" },
  "Closed loop: error time histories for Δx_Fy ≥ 0 (base on its isolators, `servo_150hz`).")

r:section "Data"
for _, run in ipairs(runs) do
  local pre, closed = run.inst.csv or "", run.tc ~= nil
  local suffix = pre ~= "" and ("_" .. pre:gsub("_$", "")) or ""
  r:para("- `%s`: `trend%s.csv`%s: every trend cell%s with its relative change and the metric values in the stated "
    .. "direction.", run.inst.stage, suffix, closed and (", `trend%s_closed.csv`"):format(suffix) or "",
    closed and " (open, closed loop)" or "")
  for _, row in ipairs(rows) do
    r:para("- `sweeps/%s%s.csv`%s: every metric of every case of the %s sweep on `%s`%s (SI units).", pre, row.path,
      closed and (", `sweeps/%sclosed_%s.csv`"):format(pre, row.path) or "", row.name, run.inst.stage,
      closed and ", open and closed loop" or "")
  end
end
r:para "- `sweeps/cases/*.json`: the full results of every case."
study.finish(ctx, r)
