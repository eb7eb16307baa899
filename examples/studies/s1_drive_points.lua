-- S1 (STUDIES.md; paper §3.1, Fig. 8, Table 1): the positions of the
-- driving-force acting points. Sweeps Δz_Fx, Δx_Fy and Δz_Fy one at a time
-- on the H-type reference stage and computes Table 1.
--   nanostage study S1 [--quick] [-o DIR]
local ns = require "nanostage"
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"

local ctx = study.context "S1"
local stage = ns.stage "htype_reference"
local mm = function(v) return ("%g mm"):format(v) end
local vals = ctx.quick and { 0, 10 } or { -20, -10, -5, 0, 5, 10, 20 }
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
local t, res = study.sweep_rows(ctx, stage, rows, { series = true, extract = extract })

local r = report.new "S1 Positions of the driving-force acting points (paper §3.1, Fig. 8, Table 1)"
r:section "Setup"
r:para("Stage `htype_reference` (base clamped, open loop, no flatness error, no floor vibration), the "
  .. "library's scan–step–scan (scan 100 mm at 250 mm/s, 9.81 m/s²; step 40 mm at 400 mm/s, 6.03 m/s²; "
  .. "0.5 s settle window). Each offset swept alone over %s mm%s; metrics in every phase of every error "
  .. "signal this build has (%s). MA/MSD use an 8 mm slit at the scan speed (%.0f ms).",
  table.concat(vals, ", "), ctx.quick and " (quick mode: two values)" or "",
  table.concat(res["Δz_Fx"].cases[1].metrics._info.signals, ", "),
  1e3 * res["Δz_Fx"].cases[1].metrics._info.window_s)
r:para(pcall(stage.get, stage, "servo") and "The paper's stage runs open loop, and so does this study; the servo exists in this build (issue 8, `servo_150hz`) and S5 reports closed loop beside open loop." or "The paper's stage runs open loop; the closed-loop variant of STUDIES.md waits for the servo (issue 8): not available in this build.")

r:section "Trend table"
local tot = study.trend_section(r, t, "offset", PAPER_MD, PAPER)

r:section "Findings"
local function rel(name, s, g) return (study.spread(res[name].cases, s, g)) end
local function pct(x) return ("%.0f %%"):format(100 * x) end
-- F1: Δz_Fx leaves Sca nearly unchanged but changes the working-phase oscillation
do
  local function worst(name, g, cases)
    local w, ws = 0, "—"
    for _, sg in ipairs(t.signals) do
      local x = study.spread(cases or res[name].cases, sg, g)
      if x > w then w, ws = x, study.label(sg) end
    end
    return w, ws
  end
  local sca, sca_s = worst("Δz_Fx", "Sca")
  local scw, scw_s = worst("Δz_Fx", "Scw")
  -- diagnostic: the same offsets with AB_bs_h 20 mm above the beam's CoM height
  local diag = require("nanostage.sweep").compare(stage, {
    { "bs_h.dz = 20 mm, Δz_Fx = 0", { ["bs_h.dz"] = "20 mm" } },
    { "bs_h.dz = 20 mm, Δz_Fx = 20 mm", { ["bs_h.dz"] = "20 mm", ["drive.x.dz"] = "20 mm" } },
  }, study.sweep_opts(ctx, "diag_bs_h_dz"))
  local dscw, dscw_s = worst(nil, "Scw", diag.cases)
  local dsca, dsca_s = worst(nil, "Sca", diag.cases)
  r:finding { claim = "Δz_Fx hardly changes the errors in the scan acceleration phases but changes the beam's "
      .. "pose oscillation in the working phases, which reaches the slider through AB_bs_h.",
    verdict = scw < 0.1 and "not reproduced" or (sca < 0.1 and "reproduced" or "partly"),
    reason = ("Over the Δz_Fx sweep the largest change of any slider error is %s in Sca (%s) and %s in Scw (%s). "
      .. "The x force's moment pitches the beam, but in the reference instance the AB_bs_h pads sit at the beam's "
      .. "CoM height (beam and slider CoMs both 60 mm above the guide plane, bs_h.dz = 0), so the beam's pitch "
      .. "moves the guide faces only to second order and does not reach the slider. Check: with AB_bs_h raised "
      .. "20 mm (bs_h.dz), Δz_Fx = 0 → 20 mm changes the slider errors by up to %s in Scw (%s) and %s in Sca (%s). "
      .. "The paper's finding depends on that height offset, which its stage has and ours does not.")
      :format(pct(sca), sca_s, pct(scw), scw_s, pct(dscw), dscw_s, pct(dsca), dsca_s) }
end
-- F2: Δx_Fy and Δz_Fy act on the stepping errors
do
  local parts, strong = {}, 0
  for _, name in ipairs { "|Δx_Fy|", "|Δz_Fy|" } do
    for _, s in ipairs { "e_thz", "e_y", "e_thx", "e_z" } do
      local x = rel(name, s, "St")
      if x >= 0.5 then strong = strong + 1 end
      parts[#parts + 1] = ("%s→%s St %s"):format(name, study.label(s), pct(x))
    end
  end
  r:finding { claim = "Δx_Fy and Δz_Fy strongly affect the errors during stepping.",
    verdict = strong >= 4 and "reproduced" or (strong >= 2 and "partly" or "not reproduced"),
    reason = ("Spread of the stepping-phase |error| peaks: %s. Δx_Fy puts the y force off the slider's CoM in x, "
      .. "a yaw moment F_y·Δx_Fy during the step (θz, then x through the Abbe arm); Δz_Fy gives a pitch moment "
      .. "about x (θx, z). In the reference stage, which is symmetric, y, θx and z errors in the step are "
      .. "numerically zero without the offset, so any offset is a large relative change."):format(table.concat(parts, "; ")) }
end
-- F3: the Abbe paths of the measurement errors
do
  local case = res["|Δx_Fy|"].cases[#res["|Δx_Fy|"].cases]
  local e = case.extra or {}
  if not e.mx then
    r:finding { claim = "The Rx and Rz motion errors feed the y measurement error; Ry and Rz feed the x measurement error.",
      verdict = "not available", reason = "This build's runs carry no e_mx/e_my (interferometers, issue 3)." }
  else
    local function terms(fit, regs)
      local out = {}
      for i, g in ipairs(regs) do
        local peak = study.value(case.metrics, g, "AL", "maxabs") or 0
        out[#out + 1] = peak > 1e-11 and ("%s × %.3g m (r = %.2f)"):format(study.label(g), fit.coef[i], fit.corr[i])
          or (study.label(g) .. " numerically zero here")
      end
      return table.concat(out, ", ")
    end
    r:finding { claim = "The Rx and Rz motion errors feed the y measurement error; Ry and Rz feed the x measurement error.",
      verdict = (e.mx.r2 > 0.9 and e.my.r2 > 0.9) and "reproduced" or "partly",
      reason = ("In the case %s, a least-squares fit of e_my on (e_θx, e_θz) explains %.1f %% of its sum of squares "
        .. "(%s) and e_mx on (e_θy, e_θz) %.1f %% (%s): the measurement errors are Abbe errors of the rotations "
        .. "at the beams' offsets from O_t. In our symmetric instance the slider hardly pitches or rolls, so the "
        .. "Rz path dominates; what the rotations leave of e_mx is the rest of the measurement model (the "
        .. "interferometer's own geometry), not a rotation.")
        :format(case.label, 100 * e.my.r2, terms(e.my, { "e_thx", "e_thz" }), 100 * e.mx.r2, terms(e.mx, { "e_thy", "e_thz" })) }
  end
end
-- F4: positioning errors grow with the offsets (ideal-joint force assignment)
do
  local c = t.rows[2].cells
  local pe = c.e_x.PE.symbol
  local lo, hi = study.spread(res["|Δx_Fy|"].cases, "e_x", "PE", "std")
  local _, a, b = study.spread(res["|Δx_Fy|"].cases, "e_x", "PE", "std")
  r:finding { claim = "The x and y positioning errors grow with the offsets, because the force assignment assumes ideal joints.",
    verdict = (pe == "↓") and "reproduced" or (pe:match "[↓]" and "partly" or "not reproduced"),
    reason = ("e_x in the settle window (PE) as |Δx_Fy| decreases: %s (std from %s to %s over the sweep, spread %s). "
      .. "The feed-forward F = m·a pushes every body as if rigidly joined; an off-CoM acting point adds a moment "
      .. "that excites the slider's yaw and the beam's flexure-yaw mode, which ring on in the settle window.")
      :format(pe, study.fmt(a, "e_x"), study.fmt(b, "e_x"), pct(lo)) }
  local _ = hi
end
r:para("Table 1 overall: %d of the paper's %d arrows have the same direction here, %d the opposite, %d show no "
  .. "substantial effect in our model; %d arrows appear only here.", tot.agree, tot.paper, tot.opposite, tot.missed, tot.extra)

r:section "Figures"
local cases = {}
for _, c in ipairs(res["Δz_Fx"].cases) do
  if c.si["drive.x.dz"] >= 0 then cases[#cases + 1] = c end
end
r:figure(plot.time_history(cases, ctx.dir .. "/fig8_dz_fx.png", { title = "S1: error time histories, Δz_Fx (Fig. 8 layout)" })
  :match "[^/]+$", "Error time histories for Δz_Fx ≥ 0, phases shaded (Sca, Scw, St, PE).")
cases = {}
for _, c in ipairs(res["|Δx_Fy|"].cases) do
  if c.si["drive.y.dx"] >= 0 then cases[#cases + 1] = c end
end
r:figure(plot.time_history(cases, ctx.dir .. "/fig8_dx_fy.png", { title = "S1: error time histories, Δx_Fy" })
  :match "[^/]+$", "Error time histories for Δx_Fy ≥ 0.")
r:figure(plot.bars(cases, ctx.dir .. "/bars_dx_fy.png", { title = "S1: phase maxima across Δx_Fy" }):match "[^/]+$",
  "Largest |error| per phase across Δx_Fy (PE0: the settle window with the static value removed).")

r:section "Data"
r:para "- `trend.csv`: every trend cell with its relative change and the metric values in the stated direction."
for _, row in ipairs(rows) do
  r:para("- `sweeps/%s.csv`: every metric of every case of the %s sweep (SI units); `sweeps/cases/*.json` the full results.",
    row.path, row.name)
end
study.finish(ctx, r)
