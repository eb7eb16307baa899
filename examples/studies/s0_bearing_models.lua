-- S0 (docs/STUDIES.md; paper Fig. 4, Fig. 9, Fig. 20): aerostatic bearing
-- equivalent models — the Richards fit of a load-gap curve, its
-- stiffness and rated point, three nonlinear models of equal rated
-- stiffness, and the original versus modified AB_bs_h bearing of S5.
--   nanostage study S0 [--quick] [-o DIR]
local ns = require "nanostage"
local core = ns.core
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"

local ctx = study.context "S0"
local aero = ns.template.load "aerostatic"
ns.template.register_kinds()
local function bearing(name) return ns.library.load("bearing", name) end

local r = report.new "S0 Aerostatic bearing equivalent models (paper Fig. 4, Fig. 9, Fig. 20)"
r:section "Setup"
r:para("The load–gap points of `orifice_40mm_5bar_measured` (25 points, 3–15 µm), fitted with the "
  .. "Richards model f = a/(1 + exp(b − c·h/µm))^(1/d) by `core.fit_richards` (GSL Levenberg–Marquardt); the "
  .. "library's equal-rated-stiffness trio (`s2c_orifice_4bar_peak`, `s2c_orifice_6bar`, `s2c_porous_5bar`); the "
  .. "original (`orifice_40mm_5bar`, 8 µm) and modified (`orifice_40mm_5bar_modified`, 6 µm) AB_bs_h bearings. "
  .. "No dynamics is run; quick mode is the same study. The points are not measured: they are computed with the "
  .. "lumped orifice model (docs/PARAMETERS.md, Load–gap points) and stand in for the experimental curve the paper "
  .. "cites (its Ref. [35]), which the repository does not have. Fitting them checks the fitting procedure, not "
  .. "the Richards model against an experiment.")

local meas = bearing "orifice_40mm_5bar_measured"
local fit, ferr
if core.fit_richards then fit, ferr = core.fit_richards(meas.table.h, meas.table.F) end
local lib = aero.load(bearing "orifice_40mm_5bar")

r:section "Trend table"
r:para "S0 has no trend table (no dynamics); its table is the fit and the rated points:"
local rows = {}
if fit then
  rows[#rows + 1] = { "fit of the model points", ("%.2f N"):format(fit.a), ("%.3f"):format(fit.b), ("%.3f"):format(fit.c),
    ("%.3f"):format(fit.d), ("%.3f N RMS, %.3f N max"):format(fit.rms_residual, fit.max_residual) }
end
do
  local res, mx = 0, 0
  for i, h in ipairs(meas.table.h) do
    local f = core.load_eval(lib, h)
    res, mx = res + (f - meas.table.F[i]) ^ 2, math.max(mx, math.abs(f - meas.table.F[i]))
  end
  rows[#rows + 1] = { "library orifice_40mm_5bar", ("%.2f N"):format(lib.a), ("%.3f"):format(lib.b), ("%.3f"):format(lib.c),
    ("%.3f"):format(lib.d), ("%.3f N RMS, %.3f N max"):format(math.sqrt(res / #meas.table.h), mx) }
end
r:table({ "model", "a", "b", "c", "d", "residual on the 25 points" }, rows)

local TRIO = {
  { "A: s2c_orifice_4bar_peak", "s2c_orifice_4bar_peak" },
  { "B: s2c_orifice_6bar", "s2c_orifice_6bar" },
  { "C: s2c_porous_5bar", "s2c_porous_5bar" },
}
local trows, curves = {}, {}
for i, t in ipairs(TRIO) do
  local b = bearing(t[2])
  local hr = b.linear.hr
  local f, k = core.load_eval(aero.load(b), hr)
  -- the stiffness peak by a fine scan of the nonlinear curve
  local kp, hp = 0, 0
  for j = 0, 1200 do
    local h = 2e-6 + j * 1e-8
    local _, kk = core.load_eval(aero.load(b), h)
    if kk > kp then kp, hp = kk, h end
  end
  trows[#trows + 1] = { t[1], ("%.3f µm"):format(hr * 1e6), ("%.2f N"):format(f), ("%.3f N/µm"):format(k * 1e-6),
    ("%.3f N/µm at %.2f µm"):format(kp * 1e-6, hp * 1e6), ("%.0f %%"):format(100 * k / kp), ratio = k / kp }
  curves[i] = { label = t[1], load = aero.load(b), h = { 3e-6, 15e-6 }, rated = hr, style = i }
end
r:para "Three nonlinear models with the same rated stiffness:"
r:table({ "model", "rated gap", "load", "stiffness", "peak stiffness", "rated / peak" }, trows)

local orig, mod = bearing "orifice_40mm_5bar", bearing "orifice_40mm_5bar_modified"
local fo, ko = core.load_eval(aero.load(orig), 8e-6)
local fm, km = core.load_eval(aero.load(mod), 6e-6)
r:para "The AB_bs_h bearings of S5 at their design film thickness:"
r:table({ "bearing", "film", "load", "stiffness" }, {
  { "original orifice_40mm_5bar", "8 µm", ("%.1f N"):format(fo), ("%.2f N/µm"):format(ko * 1e-6) },
  { "modified orifice_40mm_5bar_modified", "6 µm", ("%.1f N"):format(fm), ("%.2f N/µm"):format(km * 1e-6) },
})

r:section "Findings"
local span = 0
for _, F in ipairs(meas.table.F) do span = math.max(span, F) end
r:finding { paper = "§2.2", quote = "As shown in Fig. 4, the accuracy of Richards model can be verified by citing "
    .. "experimental data from Ref. [35].",
  na = "the repository has no experimental load–gap data; the points fitted here come from the lumped orifice model",
  reason = fit and ("On those model points the fit's RMS residual is %.3f N (%.2f %% of the largest load), the largest "
      .. "%.3f N after %d iterations, and the library's Richards coefficients for the same pad (a %.2f N, b %.3f, c %.3f, "
      .. "d %.3f) agree with the fit (a %.2f N, b %.3f, c %.3f, d %.3f): the fitting procedure works, but a fit to "
      .. "points generated by a smooth model says nothing about how well eq. 1 describes a real pad.")
      :format(fit.rms_residual, 100 * fit.rms_residual / span, fit.max_residual, fit.iterations or 0, lib.a, lib.b, lib.c,
        lib.d, fit.a, fit.b, fit.c, fit.d)
    or ("core.fit_richards is not in this build: " .. tostring(ferr or "missing")) }
-- the trio: equal rated stiffness, and how much each pad's stiffness moves with ±1 µm of film around its rated gap
local kr, ratio, swing = {}, {}, {}
for i, t in ipairs(TRIO) do
  local b = bearing(t[2])
  local L = aero.load(b)
  local _, k = core.load_eval(L, b.linear.hr)
  local _, kp1 = core.load_eval(L, b.linear.hr + 1e-6)
  local _, km1 = core.load_eval(L, b.linear.hr - 1e-6)
  kr[i], ratio[i] = k, trows[i].ratio
  swing[i] = math.max(math.abs(kp1 - k), math.abs(km1 - k)) / k
end
local krmin, krmax = math.min(kr[1], kr[2], kr[3]), math.max(kr[1], kr[2], kr[3])
local others = math.min(swing[2], swing[3])
r:finding { paper = "§3.2.2", quote = "Operating stiffness is not easily affected by the variation in gas film thickness "
    .. "when the rated operating stiffness is close to the maximum stiffness.",
  claim = "Of three pads with one rated stiffness, the one rated at its stiffness peak (A) changes its stiffness least "
    .. "with the film.",
  checks = {
    { "spread of the three rated stiffnesses", (krmax - krmin) / krmax, "<", 0.02, fmt = "pct1" },
    { "rated / peak stiffness of pad A", ratio[1], ">=", 0.98, fmt = "pct1" },
    { "stiffness change of pad A over ±1 µm of film", swing[1], "<", others, fmt = "pct1",
      at = ("B %.1f %%, C %.1f %%"):format(100 * swing[2], 100 * swing[3]) },
  },
  reason = ("Rated at %s; rated/peak %s (A), %s (B), %s (C): A sits at its peak (dk/dh = 0), B and C on the falling "
    .. "branch, where the stiffness changes to first order with the gap (their dynamics: S2c). The third check's "
    .. "threshold is the smaller change of B and C."):format(trows[1][4], trows[1][6], trows[2][6], trows[3][6]) }
r:finding { paper = "§4", quote = "The aerostatic bearing product applied in AB_bs_h was replaced with the one that can "
    .. "reach higher stiffness by slightly reducing the initial film thickness.",
  claim = "The modified AB_bs_h bearing (6 µm film) is stiffer than the original (8 µm).",
  checks = { { "stiffness of the modified bearing at 6 µm / the original at 8 µm", km / ko, ">=", 1.10, fmt = "ratio" } },
  reason = ("%.2f N/µm at 6 µm against %.2f N/µm at 8 µm: the smaller orifice moves the stiffness peak to the "
    .. "smaller gap."):format(km * 1e-6, ko * 1e-6) }

r:section "Figures"
local cv = { { label = "orifice 40 mm 5 bar (library Richards)", load = lib, h = { 3e-6, 15e-6 }, rated = 7.374e-6,
  points = { h = meas.table.h, F = meas.table.F, label = "lumped-model points" } } }
if fit then
  cv[#cv + 1] = { label = "Richards fit of the points", load = { kind = "richards", a = fit.a, b = fit.b, c = fit.c,
    d = fit.d, h_unit = fit.h_unit }, h = { 3e-6, 15e-6 }, style = 2 }
end
r:figure(plot.bearing_curves(cv, ctx.dir .. "/fig4_fit.png", { title = "S0: load–gap data, Richards fit and stiffness (Fig. 4)" })
  :match "[^/]+$", "Load–gap points of the lumped orifice model (not measured), the Richards fit and the stiffness; the dot marks the AB_bb_v rated point of the reference stage.")
r:figure(plot.bearing_curves(curves, ctx.dir .. "/fig16_trio.png", { title = "S0: three nonlinear models of equal rated stiffness" })
  :match "[^/]+$", "The S2c trio with their rated points (equal stiffness, different positions on the curve).")
r:figure(plot.bearing_curves({
  { label = "original, 8 µm", load = aero.load(orig), h = { 2e-6, 15e-6 }, rated = 8e-6 },
  { label = "modified, 6 µm", load = aero.load(mod), h = { 2e-6, 15e-6 }, rated = 6e-6, style = 2 },
}, ctx.dir .. "/fig20_bs_h.png", { title = "S0: original vs modified AB_bs_h bearing (Fig. 20)" }):match "[^/]+$",
  "The AB_bs_h bearings of S5 with their design points.")

r:section "Data"
local csv = { "gap_um,points_N,library_N,library_k_N_per_um" .. (fit and ",fit_N" or "") }
for i, h in ipairs(meas.table.h) do
  local f, k = core.load_eval(lib, h)
  local row = ("%.4f,%.4f,%.4f,%.4f"):format(h * 1e6, meas.table.F[i], f, k * 1e-6)
  if fit then
    row = row .. (",%.4f"):format(core.load_eval({ kind = "richards", a = fit.a, b = fit.b, c = fit.c, d = fit.d, h_unit = fit.h_unit }, h))
  end
  csv[#csv + 1] = row
end
r:para("- `%s`: the points (lumped orifice model), the library curve and its stiffness, the fit.", study.write(ctx, "fit.csv", table.concat(csv, "\n") .. "\n"))
study.finish(ctx, r)
