-- S1 (docs/STUDIES.md; paper §3.1, Fig. 8, Table 1): the positions of the
-- driving-force acting points. Sweeps Δz_Fx, Δx_Fy and Δz_Fy one at a time
-- on the H-type reference stage and computes Table 1.
--   nanostage study S1 [--quick] [-o DIR]
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"

local ctx, stage = study.context("S1", "htype_reference")
local mm = function(v) return ("%g mm"):format(v) end
local vals = ctx.quick and { 0, 10 } or { -20, -10, 0, 10, 20 }
local values = {}
for i, v in ipairs(vals) do values[i] = mm(v) end

local rows = {
  { name = "Δz_Fx", path = "drive.x.dz", values = values },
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
-- the closed-loop variant: the same rows with the base on its isolators and the servo on; 0 and the extreme
-- (the trend averages ±v, so +20 mm stands for both signs)
local cvals = ctx.quick and { 0, 10 } or { 0, 20 }
local cvalues = {}
for i, v in ipairs(cvals) do cvalues[i] = mm(v) end
local groups = {}
for _, row in ipairs(rows) do study.add_loops(groups, row, cvalues) end
-- diagnostic: the same offsets with AB_bs_h 20 mm above the beam's CoM height
groups[#groups + 1] = { name = "diag", variants = {
  { "bs_h.dz = 20 mm, Δz_Fx = 0", { ["bs_h.dz"] = "20 mm" } },
  { "bs_h.dz = 20 mm, Δz_Fx = 20 mm", { ["bs_h.dz"] = "20 mm", ["drive.x.dz"] = "20 mm" } } }, csv = "diag_bs_h_dz.csv" }
local all = study.batch(ctx, stage, groups, { series = true, extract = extract })
local t, res = study.trend_of(all, "", rows)
local tc, resc = study.trend_of(all, "closed ", rows)
study.write_trends(ctx, t, tc)

local r = report.new "S1 Positions of the driving-force acting points (paper §3.1, Fig. 8, Table 1)"
r:section "Setup"
r:para("Stage `htype_reference` (base clamped, open loop, no flatness error, no floor vibration), the "
  .. "library's scan–step–scan (scan 100 mm at 250 mm/s, 9.81 m/s²; step 40 mm at 400 mm/s, 6.03 m/s²; "
  .. "0.5 s settle window). Each offset swept alone over %s mm%s; metrics in every phase of every error "
  .. "signal this build has (%s). MA/MSD use an 8 mm slit at the scan speed (%.0f ms).",
  table.concat(vals, ", "), ctx.quick and " (quick mode: two values)" or "",
  table.concat(res["Δz_Fx"].cases[1].metrics._info.signals, ", "),
  1e3 * res["Δz_Fx"].cases[1].metrics._info.window_s)
r:para("Closed-loop variant (docs/STUDIES.md: every study also runs closed loop, the base kept on its isolators): the same "
  .. "stage and offsets with `base.mount = isolated` (1.5 Hz isolators) and `servo = servo_150hz` (docs/SERVO.md: PID "
  .. "on the interferometer-measured x, y and θz, 150 Hz on x and y, 50 Hz on yaw, added to the ideal-joint "
  .. "feed-forward), each offset over %s mm (0 and the extreme; the trend averages ±v anyway; fewer values than open "
  .. "loop to keep `study all` within its time budget). The "
  .. "errors are still the motion errors of the operating point in the metrology frame (on the base).",
  table.concat(cvals, ", "))

r:section "Trend table"
local tot = study.trend_section(r, t, "offset", PAPER_MD, PAPER)
r:subsection "Closed loop"
local ctot, cdiff = study.closed_trend_section(r, t, tc, "offset", PAPER)

r:section "Findings"
local function pct(x) return ("%.0f %%"):format(100 * x) end
local function worst(cases, g, tt)
  local w, ws = 0, "—"
  for _, sg in ipairs(tt.signals) do
    local x = study.spread(cases, sg, g)
    if x > w then w, ws = x, study.label(sg) end
  end
  return w, ws
end
local F = {}
-- F1: Δz_Fx leaves Sca nearly unchanged but changes the working-phase oscillation
F[1] = function(tt, rr, closed)
  local sca, sca_s = worst(rr["Δz_Fx"].cases, "Sca", tt)
  local scw, scw_s = worst(rr["Δz_Fx"].cases, "Scw", tt)
  local why
  if not closed then
    local dscw, dscw_s = worst(all.diag.cases, "Scw", tt)
    local dsca, dsca_s = worst(all.diag.cases, "Sca", tt)
    why = ("The x force's moment pitches the beam, but in the reference instance the AB_bs_h pads sit at the beam's "
      .. "CoM height (beam and slider CoMs both 60 mm above the guide plane, bs_h.dz = 0), so the beam's pitch "
      .. "moves the guide faces only to second order and does not reach the slider. Check: with AB_bs_h raised "
      .. "20 mm (bs_h.dz), Δz_Fx = 0 → 20 mm changes the slider errors by up to %s in Scw (%s) and %s in Sca (%s). "
      .. "The paper's finding depends on that height offset, which its stage has and ours does not.")
      :format(pct(dscw), dscw_s, pct(dsca), dsca_s)
  else
    local moved = {}
    for _, sg in ipairs(tt.signals) do
      if study.spread(rr["Δz_Fx"].cases, sg, "Scw") >= 0.1 then moved[#moved + 1] = study.label(sg) end
    end
    why = (#moved > 0 and ("Closed loop Δz_Fx changes %s in Scw, where open loop (clamped) it changed nothing: the "
      .. "guided directions, not the x, y and θz the servo holds. A likely path (not isolated here: the servo and "
      .. "the isolators come together): the x force's moment F_x·Δz_Fx, which the clamped base passed to the "
      .. "ground, now tilts the base on its 1.5 Hz isolators, and the slider's pose relative to the base moves in "
      .. "its guided directions. The paper's path, the beam's pitch reaching the slider through AB_bs_h, still does "
      .. "not appear (AB_bs_h sits at the beam's CoM height)."):format(table.concat(moved, ", "))
      or "The servo acts on x, y and θz only; the beam's pitch from Δz_Fx still does not reach the slider.")
  end
  return { claim = "Δz_Fx hardly changes the errors in the scan acceleration phases but changes the beam's "
      .. "pose oscillation in the working phases, which reaches the slider through AB_bs_h.",
    verdict = scw < 0.1 and "not reproduced" or (sca < 0.1 and "reproduced" or "partly"),
    reason = ("Over the Δz_Fx sweep the largest change of any slider error is %s in Sca (%s) and %s in Scw (%s). %s")
      :format(pct(sca), sca_s, pct(scw), scw_s, why), sca = sca, scw = scw }
end
-- F2: Δx_Fy and Δz_Fy act on the stepping errors
F[2] = function(tt, rr, closed)
  local parts, strong = {}, 0
  for _, name in ipairs { "|Δx_Fy|", "|Δz_Fy|" } do
    for _, s in ipairs { "e_thz", "e_y", "e_thx", "e_z" } do
      local x = study.spread(rr[name].cases, s, "St")
      if x >= 0.5 then strong = strong + 1 end
      parts[#parts + 1] = ("%s→%s St %s"):format(name, study.label(s), pct(x))
    end
  end
  return { claim = "Δx_Fy and Δz_Fy strongly affect the errors during stepping.",
    verdict = strong >= 4 and "reproduced" or (strong >= 2 and "partly" or "not reproduced"), strong = strong,
    reason = ("Spread of the stepping-phase |error| peaks: %s. %s"):format(table.concat(parts, "; "), closed
      and ("Closed loop the step's errors no longer start from zero: the loop's tracking error of the step itself "
        .. "(the same in every case) is in every signal, so an offset's moment changes them by a smaller fraction; "
        .. "what stays large is the rotation each offset's moment drives directly: θz from Δx_Fy (the yaw loop has "
        .. "only 50 Hz) and θx from Δz_Fy (not controlled).")
      or ("Δx_Fy puts the y force off the slider's CoM in x, a yaw moment F_y·Δx_Fy during the step (θz, then x "
        .. "through the Abbe arm); Δz_Fy gives a pitch moment about x (θx, z). In the reference stage, which is "
        .. "symmetric, y, θx and z errors in the step are numerically zero without the offset, so any offset is a "
        .. "large relative change.")) }
end
-- F3: the Abbe paths of the measurement errors
F[3] = function(tt, rr, closed)
  local case = rr["|Δx_Fy|"].cases[#rr["|Δx_Fy|"].cases]
  local e = case.extra or {}
  local claim = "The Rx and Rz motion errors feed the y measurement error; Ry and Rz feed the x measurement error."
  if not e.mx then
    return { claim = claim, verdict = "not available", reason = "This build's runs carry no e_mx/e_my (the stage has no interferometers)." }
  end
  local function terms(fit, regs)
    local out = {}
    for i, g in ipairs(regs) do
      local peak = study.value(case.metrics, g, "AL", "maxabs") or 0
      out[#out + 1] = peak > 1e-11 and ("%s × %.3g m (r = %.2f)"):format(study.label(g), fit.coef[i], fit.corr[i])
        or (study.label(g) .. " numerically zero here")
    end
    return table.concat(out, ", ")
  end
  return { claim = claim, verdict = (e.mx.r2 > 0.9 and e.my.r2 > 0.9) and "reproduced" or "partly", r2 = e,
    reason = ("In the case %s, a least-squares fit of e_my on (e_θx, e_θz) explains %.1f %% of its sum of squares "
      .. "(%s) and e_mx on (e_θy, e_θz) %.1f %% (%s): the measurement errors are Abbe errors of the rotations "
      .. "at the beams' offsets from O_t. %s")
      :format(case.label, 100 * e.my.r2, terms(e.my, { "e_thx", "e_thz" }), 100 * e.mx.r2, terms(e.mx, { "e_thy", "e_thz" }),
        closed and ("Closed loop the servo drives the *measured* x and y to the reference, so e_mx ≈ −(the motion "
          .. "error the loop leaves) and the Abbe terms move into e_x and e_y: the measurement error becomes a motion "
          .. "error (docs/SERVO.md §8), and the fit on the rotations alone explains what remains of e_m.")
        or ("In our symmetric instance the slider hardly pitches or rolls, so the Rz path dominates; what the "
          .. "rotations leave of e_mx is the rest of the measurement model (the interferometer's own geometry), not a "
          .. "rotation.")) }
end
-- F4: positioning errors grow with the offsets (ideal-joint force assignment)
F[4] = function(tt, rr, closed)
  local pe = tt.rows[2].cells.e_x.PE.symbol
  local lo, a, b = study.spread(rr["|Δx_Fy|"].cases, "e_x", "PE", "std")
  return { claim = "The x and y positioning errors grow with the offsets, because the force assignment assumes ideal joints.",
    verdict = (pe == "↓") and "reproduced" or (pe:match "[↓]" and "partly" or "not reproduced"), pe = pe,
    reason = ("e_x in the settle window (PE) as |Δx_Fy| decreases: %s (std from %s to %s over the sweep, spread %s). %s")
      :format(pe, study.fmt(a, "e_x"), study.fmt(b, "e_x"), pct(lo), closed
        and ("Closed loop the feedback corrects the slow part of what the ideal-joint feed-forward gets wrong (the x "
          .. "integrator removes the static part), and the settle-window std no longer starts from a few nm: the loop "
          .. "and the isolated base add their own. The acting point still matters: the off-CoM y force's yaw moment "
          .. "rings the slider's yaw and the beam's modes, which the 50 Hz yaw loop cannot follow, and the x loop "
          .. "then follows the yawed interferometer reading.")
        or ("The feed-forward F = m·a pushes every body as if rigidly joined; an off-CoM acting point adds a moment "
          .. "that excites the slider's yaw and the beam's flexure-yaw mode, which ring on in the settle window.")) }
end
local open_f, closed_f = {}, {}
for i, f in ipairs(F) do
  open_f[i] = f(t, res, false)
  r:finding(open_f[i])
end
r:para("Table 1 overall: %d of the paper's %d arrows have the same direction here, %d the opposite, %d show no "
  .. "substantial effect in our model; %d arrows appear only here.", tot.agree, tot.paper, tot.opposite, tot.missed, tot.extra)
r:subsection "Closed loop"
r:para("Each of the paper's findings judged by the same rule on the closed-loop sweeps (base isolated, `servo_150hz`). "
  .. "Table 1 closed loop: %d of the paper's %d arrows agree (open loop %d), %d opposite, %d without effect; %d of "
  .. "the cells with an arrow in either loop keep their symbol, %d change.", ctot.agree, ctot.paper, tot.agree,
  ctot.opposite, ctot.missed, cdiff.same, cdiff.changed)
for i, f in ipairs(F) do
  closed_f[i] = f(tc, resc, true)
  local o = open_f[i]
  local cmp = ""
  if i == 1 then
    cmp = (" Open loop: %s in Sca, %s in Scw."):format(pct(o.sca), pct(o.scw))
  elseif i == 2 then
    cmp = (" Open loop %d of 8 of these spreads were ≥ 50 %%, closed loop %d."):format(o.strong, closed_f[i].strong)
  elseif i == 3 and o.r2 and closed_f[i].r2 then
    cmp = (" Open loop the same fits explained %.1f %% (e_my) and %.1f %% (e_mx)."):format(100 * o.r2.my.r2, 100 * o.r2.mx.r2)
  elseif i == 4 then
    cmp = (" Open loop the PE trend of e_x was %s."):format(o.pe)
  end
  r:closed_finding { claim = closed_f[i].claim, verdict = closed_f[i].verdict, open = o.verdict,
    reason = closed_f[i].reason .. cmp }
end

r:section "Figures"
local function positive(path) return function(c) return c.si[path] >= 0 end end
local cases = study.pick(res["Δz_Fx"].cases, positive "drive.x.dz")
study.figure(ctx, r, plot.time_history, cases, "fig8_dz_fx.png", { title = "S1: error time histories, Δz_Fx (Fig. 8 layout)" },
  "Error time histories for Δz_Fx ≥ 0, phases shaded (Sca, Scw, St, PE).")
cases = study.pick(res["|Δx_Fy|"].cases, positive "drive.y.dx")
study.figure(ctx, r, plot.time_history, cases, "fig8_dx_fy.png", { title = "S1: error time histories, Δx_Fy" },
  "Error time histories for Δx_Fy ≥ 0.")
study.figure(ctx, r, plot.bars, cases, "bars_dx_fy.png", { title = "S1: phase maxima across Δx_Fy" },
  "Largest |error| per phase across Δx_Fy (PE0: the settle window with the static value removed).")

cases = study.pick(resc["|Δx_Fy|"].cases, positive "drive.y.dx", function(c) return (c.label:gsub(", closed loop", "")) end)
study.figure(ctx, r, plot.time_history, cases, "fig8_dx_fy_closed.png",
  { title = "S1 closed loop (isolated base, servo_150hz): error time histories, Δx_Fy" },
  "Closed loop: error time histories for Δx_Fy ≥ 0 (base on its isolators, `servo_150hz`).")

r:section "Data"
r:para "- `trend.csv`, `trend_closed.csv`: every trend cell (open, closed loop) with its relative change and the metric values in the stated direction."
for _, row in ipairs(rows) do
  r:para("- `sweeps/%s.csv`, `sweeps/closed_%s.csv`: every metric of every case of the %s sweep, open and closed loop "
    .. "(SI units); `sweeps/cases/*.json` the full results.", row.path, row.path, row.name)
end
study.finish(ctx, r)
