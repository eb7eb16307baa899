-- S5 (docs/STUDIES.md; paper §4, Tables 5-6, Fig. 21): the packaging-lithography
-- stage, original and optimized schemes; Table 6 of the positioning error in
-- the 0.5 s settle window after the step, and the stage specification. The
-- schemes are the library stages htype_packaging_original/_optimized (Table 5
-- on htype_reference) and, for the second instance, Table 5's values set on
-- htype_paper (read from those library stages).
--   nanostage study S5 [--quick] [-o DIR]
local ns = require "nanostage"
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"
local sweep = require "nanostage.sweep"
local library = require "nanostage.library"

local ctx = study.context "S5"
local SPEC_MEAN, SPEC_STD = 20e-9, 35e-9
local schemes = { "htype_packaging_original", "htype_packaging_optimized" }
local PAPER = { htype_packaging_original = { -11.0, 15.9, -1.1, 5.8 }, htype_packaging_optimized = { -6.4, 11.4, -0.7, 3.5 } }

-- each scheme is its own library stage: run them as a two-case sweep of "which stage"
local results, closed = {}, {}
local has_servo = pcall(ns.stage("htype_reference").get, ns.stage "htype_reference", "servo")
for _, name in ipairs(schemes) do
  local variants = { { name, {} } }
  if has_servo then variants[2] = { name .. ", closed loop", { servo = study.INSTANCES[1].servo } } end
  local res = sweep.compare(ns.stage(name), variants, study.sweep_opts(ctx, name, { series = true, tag = "samples",
    extract = function(run) return { samples = study.samples(run, study.signals(run), 4) } end }))
  results[name], closed[name] = res.cases[1], res.cases[2]
end

-- the second instance: Table 5's parameters (the ones the two library stages set) on htype_paper; every other
-- parameter stays htype_paper's (its Δz_Fy = +20 mm, AB_bs_h 55 mm below the slider's CoM, ...)
local TABLE5 = { "drive.x.dz", "drive.y.dx", "bs_v.dx", "bs_v.dy", "bs_h.dy", "bs_h.bearing", "bs_h.gap" }
local function table5(name)
  local raw = library.get("stage", name)
  local set = {}
  for _, path in ipairs(TABLE5) do
    local v = raw.params
    for k in path:gmatch "[^.]+" do v = type(v) == "table" and v[k] or nil end
    if v == nil then error(("S5: library stage '%s' has no %s (Table 5)"):format(name, path), 0) end
    set[path] = v
  end
  return set
end
local PINST = study.INSTANCES[2]
local pvariants = { { "original", table5(schemes[1]) }, { "optimized", table5(schemes[2]) } }
if has_servo then -- the closed-loop part: the same schemes with htype_paper's servo (docs/SERVO.md §4.1)
  for i = 1, 2 do
    local set = { servo = PINST.servo }
    for k, v in pairs(pvariants[i][2]) do set[k] = v end
    pvariants[#pvariants + 1] = { pvariants[i][1] .. ", closed loop", set }
  end
end
local pres = sweep.compare(ns.stage(PINST.stage), pvariants,
  study.sweep_opts(ctx, PINST.csv .. "schemes", { series = true, tag = "samples",
    extract = function(run) return { samples = study.samples(run, study.signals(run), 4) } end }))
local paper_results = { [schemes[1]] = pres.cases[1], [schemes[2]] = pres.cases[2] }
local paper_closed = { [schemes[1]] = pres.cases[3], [schemes[2]] = pres.cases[4] }

local r = report.new "S5 Design of a packaging-lithography stage (paper §4, Tables 5-6, Fig. 21)"
-- the closed-loop part of a run's schemes (beyond the paper): Table 6 closed loop and its finding; the SISO
-- loop margins of the instance's servo on each scheme (docs/SERVO.md §4.1)
local loop = require "nanostage.study_loop"
local function CLOSED_PART(run)
  local closed = run.closed
  local crows, margins = {}, {}
  for _, name in ipairs(schemes) do
    local st = run.stage_of(name)
    local mg, worst = loop.margins(st, run.inst.servo), nil
    for _, a in ipairs(loop.AXES) do
      if mg[a] and (not worst or mg[a].gm_db < worst.gm_db) then worst = mg[a]; worst.axis = a end
    end
    margins[name] = worst
    local m = closed[name].metrics
    local mean = math.max(math.abs(m.e_x.PE.mean), math.abs(m.e_y.PE.mean))
    local std = math.max(m.e_x.PE.std, m.e_y.PE.std)
    crows[#crows + 1] = { (name:gsub("htype_packaging_", "")), ("%.1f"):format(m.e_x.PE.min * 1e9),
      ("%.1f"):format(m.e_x.PE.max * 1e9), ("%.1f"):format(m.e_x.PE.mean * 1e9), ("%.1f"):format(m.e_x.PE.std * 1e9),
      ("%.1f"):format(m.e_y.PE.std * 1e9), (mean < SPEC_MEAN and std < SPEC_STD) and "meets" or "fails",
      ("%.1f dB (%s, %.0f Hz)"):format(worst.gm_db, study.label("e_" .. worst.axis), worst.gm_hz or 0) }
    print(("S5 %s%-10s closed loop: e_x PE mean %.2f nm, std %.2f nm, e_y std %.2f nm: %s the specification"):format(
      run.inst.csv and (run.inst.stage .. " ") or "", crows[#crows][1], m.e_x.PE.mean * 1e9, m.e_x.PE.std * 1e9,
      m.e_y.PE.std * 1e9, crows[#crows][7]))
  end
  r:para("The same schemes with `%s`, the servo of `%s` (docs/SERVO.md: PID on the interferometer-measured x, y, "
    .. "θz, crossovers %s on x, %s on y, %s on yaw, notches at the stage's non-collocated modes), base clamped. Table 6 "
    .. "in closed loop, nm, and the smallest SISO gain margin of the servo's loops on the scheme (docs/SERVO.md §4.1):",
    run.inst.servo, run.inst.stage, study.servo_bw(run.inst, "x"), study.servo_bw(run.inst, "y"), study.servo_bw(run.inst, "thz"))
  r:table({ "scheme", "min", "max", "mean", "std", "e_y std", "specification", "gain margin" }, crows)
  local oc, zc = closed.htype_packaging_original.metrics.e_x.PE, closed.htype_packaging_optimized.metrics.e_x.PE
  local mo, mz = margins.htype_packaging_original, margins.htype_packaging_optimized
  r:finding { claim = "In closed loop the optimized scheme is still the better one.",
    checks = { { "closed-loop e_x PE std, optimized / original", zc.std / oc.std, "<=", 0.9, fmt = "ratio",
      at = ("%.2f → %.2f nm"):format(oc.std * 1e9, zc.std * 1e9) } },
    reason = ("The servo removes the static tilt from the mean (%.2f, %.2f nm) because it holds the measured position. %s")
      :format(oc.mean * 1e9, zc.mean * 1e9, zc.std <= 0.9 * oc.std and ""
        or ("In closed loop the residual is no longer set by the offsets but by the loop against the structure: the "
          .. "stiffer AB_bs_h of the optimized scheme moves the slider's modes away from the notches `%s` has for "
          .. "`%s`, and the smallest gain margin of its loops falls from %.1f dB (original, %s at %.0f Hz) to %.1f dB "
          .. "(optimized, %s at %.0f Hz). A servo tuned to each scheme by the same rule would be the fair comparison.")
          :format(run.inst.servo, run.inst.stage, mo.gm_db, study.label("e_" .. mo.axis), mo.gm_hz or 0, mz.gm_db,
            study.label("e_" .. mz.axis), mz.gm_hz or 0)) }
end

-- the two instances' runs: the library schemes on htype_reference, Table 5 on htype_paper
local runs = {
  { inst = study.INSTANCES[1], results = results, closed = closed, stage_of = function(name) return ns.stage(name) end,
    op_dz = ns.stage(schemes[1]):get "operating_point.dz",
    -- how a test recomputes a number from the run's CSV (nanostage.rule, from = {"value", ...})
    from = function(scheme, ...) return { "value", "sweeps/" .. scheme .. ".csv", scheme, ... } end,
    no_closed = "—", what = "the library stages `htype_packaging_original` and `htype_packaging_optimized` (Table 5 on `htype_reference`)" },
  { inst = PINST, results = paper_results, closed = paper_closed, no_closed = "—",
    stage_of = function(name)
      local st = ns.stage(PINST.stage)
      for k, v in pairs(table5(name)) do st:set(k, v) end
      return st
    end,
    op_dz = ns.stage(PINST.stage):get "operating_point.dz",
    from = function(scheme, ...)
      return { "value", "sweeps/" .. PINST.csv .. "schemes.csv", scheme:gsub("htype_packaging_", ""), ... }
    end,
    what = ("`%s` with Table 5's values set (the parameters the two library stages set, read from them)"):format(PINST.stage) },
}
-- the specification over the x and y positioning errors of a run's two schemes (largest |mean|, |mean − SB|, std)
local function spec_rows(res)
  local srows = {}
  for _, name in ipairs(schemes) do
    local m = res[name].metrics
    local sp = { std = 0, mean = 0, mean0 = 0 }
    for _, s in ipairs { "e_x", "e_y" } do
      if m[s].PE.std > sp.std then sp.std, sp.std_sig = m[s].PE.std, s end
      if math.abs(m[s].PE.mean) > sp.mean then sp.mean, sp.mean_sig = math.abs(m[s].PE.mean), s end
      if math.abs(m[s].PE0.mean) > sp.mean0 then sp.mean0, sp.mean0_sig = math.abs(m[s].PE0.mean), s end
    end
    sp.ok = sp.mean < SPEC_MEAN and sp.std < SPEC_STD
    sp.ok0 = sp.mean0 < SPEC_MEAN and sp.std < SPEC_STD
    res[name].spec = sp
    srows[#srows + 1] = { (name:gsub("htype_packaging_", "")), ("%.2f (%s)"):format(sp.mean * 1e9, sp.mean_sig),
      ("%.2f (%s)"):format(sp.mean0 * 1e9, sp.mean0_sig), ("%.2f (%s)"):format(sp.std * 1e9, sp.std_sig),
      sp.ok and "meets" or "fails", sp.ok0 and "meets" or "fails" }
  end
  return srows
end
for _, run in ipairs(runs) do run.srows = spec_rows(run.results) end

-- the paper's findings on one run's two schemes
local function findings(run)
  local res = run.results
  local o, z = res.htype_packaging_original.metrics.e_x, res.htype_packaging_optimized.metrics.e_x
  local out = {}
  out[1] = { paper = "§4", quote = "As shown in Table 6 and Fig. 21, the positioning accuracy was improved.",
    claim = "The optimized scheme has the smaller settle-window positioning error (paper: std 5.8 → 3.5 nm, max 15.9 → 11.4 nm).",
    checks = { { "e_x's PE std, optimized / original", z.PE.std / o.PE.std, "<=", 0.9, fmt = "ratio",
        at = ("%.2f → %.2f nm"):format(o.PE.std * 1e9, z.PE.std * 1e9) },
      { "e_x's PE max|e|, optimized / original", z.PE.maxabs / o.PE.maxabs, "<=", 0.9, fmt = "ratio",
        at = ("%.2f → %.2f nm"):format(o.PE.maxabs * 1e9, z.PE.maxabs * 1e9) } },
    reason = "The optimized acting points and bearing centres are closer to the CoMs (smaller moments from the "
      .. "feed-forward, so less yaw ringing of the slider and the beam's flexure-yaw mode) and the stiffer AB_bs_h raises "
      .. "the slider's yaw stiffness on the beam." }
  out[2] = { paper = "§4, Table 6", quote = "original: min −11.0, max 15.9, mean −1.1, std 5.8 nm; optimized: −6.4, 11.4, "
      .. "−0.7, 3.5 nm",
    claim = "Both schemes' settle-window errors are of the paper's order: std within five times the paper's, means near zero.",
    checks = { { "original e_x PE std", o.PE.std, "<", 5 * 5.8e-9, fmt = "len", from = run.from(schemes[1], "e_x", "PE", "std") },
      { "optimized e_x PE std", z.PE.std, "<", 5 * 3.5e-9, fmt = "len", from = run.from(schemes[2], "e_x", "PE", "std") },
      { "original |e_x PE mean|", math.abs(o.PE.mean), "<", 5e-9, fmt = "len" } },
    partly = { { "original e_x PE std", o.PE.std, "<", 5 * 5.8e-9, fmt = "len" },
      { "optimized e_x PE std", z.PE.std, "<", 5 * 3.5e-9, fmt = "len" },
      { "original |e_x PE mean − SB|", math.abs(o.PE0.mean), "<", 5e-9, fmt = "len" } },
    reason = ("Means %.2f and %.2f nm (paper −1.1 and −0.7). The means are the static-balance errors: the off-centre "
      .. "AB_bs_v group (Δx_bsv, Δy_bsv) tilts the slider at rest and the tilt times the %.0f mm height of O_t above the "
      .. "slider's CoM shifts it in x (SB of e_x %.2f and %.2f nm); with SB removed the means are %.2f and %.2f nm. %s")
      :format(o.PE.mean * 1e9, z.PE.mean * 1e9, 1e3 * run.op_dz, o.SB.mean * 1e9, z.SB.mean * 1e9, o.PE0.mean * 1e9,
        z.PE0.mean * 1e9, run.inst.csv and ("On `" .. run.inst.stage .. "` Table 5 changes only the parameters it lists; "
          .. "the stage's own others (Δz_Fy, AB_bs_h's height, the higher O_t) stay, so the numbers are this stage's, "
          .. "not the paper's packaging stage's.")
          or "Our instance is not the paper's stage (its parameters are not printed), so only the order and the "
            .. "direction of the dynamic part can be compared.") }
  local so, sz = res.htype_packaging_original.spec, res.htype_packaging_optimized.spec
  local function says(sp) return ("as is %s, with SB removed %s"):format(sp.ok and "meets" or "fails", sp.ok0 and "meets" or "fails") end
  out[3] = { paper = "§2.1", quote = "Within 0.5 s after completing a stepping motion, the mean of the positioning error is "
      .. "less than 20 nm, and the maximum standard deviation is less than 35 nm.",
    claim = "The optimized scheme meets the stage specification.",
    checks = { { "optimized: largest |PE mean| of e_x, e_y", sz.mean, "<", SPEC_MEAN, fmt = "len", at = sz.mean_sig },
      { "optimized: largest PE std of e_x, e_y", sz.std, "<", SPEC_STD, fmt = "len", at = sz.std_sig } },
    partly = { { "optimized: largest |PE mean − SB|", sz.mean0, "<", SPEC_MEAN, fmt = "len", at = sz.mean0_sig },
      { "optimized: largest PE std of e_x, e_y", sz.std, "<", SPEC_STD, fmt = "len" } },
    reason = ("Optimized: %s. Original: largest |mean| %.2f nm, %.2f nm with SB removed, largest std %.2f nm: %s.%s")
      :format(says(sz), so.mean * 1e9, so.mean0 * 1e9, so.std * 1e9, says(so),
        (sz.std < SPEC_STD and so.std < SPEC_STD) and " The dynamic part meets the specification in both; the static "
          .. "tilt decides the as-is mean." or "") }
  return out
end
for _, run in ipairs(runs) do run.open_f = findings(run) end

r:section "Setup"
r:para("Two instances of the scheme pair (docs/STUDIES.md, \"Two instances\"): %s; and %s. The schemes differ as in "
  .. "Table 5: Δz_Fx −17.8 / −5.0 mm, Δx_Fy 10.5 / 5.0 mm, Δx_bsv 10.2 / 5.0 mm, Δy_bsv −3.8 / −2.0 mm, Δy_bsh −3.8 / "
  .. "−2.0 mm, and AB_bs_h `orifice_40mm_5bar` at 8 µm against the modified, stiffer `orifice_40mm_5bar_modified` at "
  .. "6 µm. No flatness error, no floor vibration, base clamped, open loop, the scan–step–scan. The positioning error "
  .. "is e_x in the settle window (PE, 0.5 s after the step ends)%s.", runs[1].what, runs[2].what,
  ctx.quick and " (quick mode runs the same cases)" or "")
r:para("Table 5 lists only the parameters the optimization changed; on `%s` the others stay its own (Δz_Fy = %.0f mm, "
  .. "AB_bs_h %.0f mm below the slider's CoM, the heavier, higher slider), so this is the paper's optimization applied to "
  .. "the paper-faithful stage, not a second copy of the paper's packaging stage, whose full parameter set is not "
  .. "printed.", PINST.stage, 1e3 * ns.stage(PINST.stage):get "drive.y.dz", -1e3 * ns.stage(PINST.stage):get "bs_h.dz")

r:section "Summary"
study.summary(r, runs, nil)

r:section "Trend table"
r:para "S5 compares two designs rather than sweeping a parameter, so its table is Table 6 (below the findings' numbers), in nm:"
for _, run in ipairs(runs) do
  r:subsection(("`%s`"):format(run.inst.stage))
  local rows = {}
  for _, name in ipairs(schemes) do
    local m = run.results[name].metrics
    local pe, pe0 = m.e_x.PE, m.e_x.PE0
    local p = PAPER[name]
    rows[#rows + 1] = { name:gsub("htype_packaging_", ""), ("%.1f"):format(pe.min * 1e9), ("%.1f"):format(pe.max * 1e9),
      ("%.1f"):format(pe.mean * 1e9), ("%.1f"):format(pe.std * 1e9), ("%.1f"):format(pe0.mean * 1e9),
      ("%.1f / %.1f / %.1f / %.1f"):format(p[1], p[2], p[3], p[4]) }
  end
  r:table({ "scheme", "min", "max", "mean", "std", "mean − SB", "paper min / max / mean / std" }, rows)
  r:para("The specification (mean positioning error < 20 nm and largest standard deviation < 35 nm within 0.5 s "
    .. "after the step), over the x and y positioning errors, with PE as is and with the static-balance value "
    .. "removed (docs/STUDIES.md; the interferometers of a real stage are zeroed at rest, which removes SB):")
  r:table({ "scheme", "largest |mean| [nm]", "largest |mean − SB| [nm]", "largest std [nm]", "spec, PE as is",
    "spec, SB removed" }, run.srows)
  for _, row in ipairs(run.srows) do
    print(("S5 %s%-10s mean %s nm, mean-SB %s nm, std %s nm: %s the specification as is, %s it with SB removed")
      :format(run.inst.csv and (run.inst.stage .. " ") or "", row[1], row[2], row[3], row[4], row[5], row[6]))
  end
end

r:section "Findings"
for _, run in ipairs(runs) do
  r:subsection(("`%s`"):format(run.inst.stage))
  for _, f in ipairs(run.open_f) do f.result = r:finding(f) end
  if run.inst.closed == false then
    r:subsection(("`%s`, closed loop"):format(run.inst.stage))
    study.closed_not_run(r, run.inst)
  elseif has_servo then
    r:subsection(("Closed loop, beyond the paper (`%s`)"):format(run.inst.stage))
    CLOSED_PART(run)
  else
    r:para "Closed loop (docs/MODEL.md §4.5) needs the servo, which this build does not have: not available."
  end
end

r:section "Figures"
local items = { results.htype_packaging_original, results.htype_packaging_optimized }
items[1].label, items[2].label = "original", "optimized"
study.figure(ctx, r, plot.time_history, items, "fig21_time_history.png", { title = "S5: original vs optimized (Fig. 21)" },
  "Error time histories of both schemes, phases shaded.")
study.figure(ctx, r, plot.time_history, items, "fig21_settle.png", { title = "S5: the settle window after the step",
  signals = { "e_x", "e_y", "e_thz" }, xlim = study.settle_xlim(items[1]) },
  "Zoom on the 0.5 s settle window: the positioning errors of Table 6.")
study.figure(ctx, r, plot.difference, items, "fig21_difference.png", { title = "S5: original − optimized, each error" },
  "The difference of the two schemes' errors, sample by sample (2.5 kHz).")
study.figure(ctx, r, plot.bars, items, "bars.png", { title = "S5: phase maxima" },
  "Largest |error| per phase for both schemes.")
local pitems = { paper_results.htype_packaging_original, paper_results.htype_packaging_optimized }
pitems[1].label, pitems[2].label = "original", "optimized"
study.figure(ctx, r, plot.time_history, pitems, "paper_fig21_settle.png",
  { title = "S5 htype_paper + Table 5: the settle window after the step", signals = { "e_x", "e_y", "e_thz" },
    xlim = study.settle_xlim(pitems[1]) },
  "`htype_paper` with Table 5's values: the settle window of both schemes.")

r:section "Data"
for _, run in ipairs(runs) do
  local csv = { "scheme,signal,min_nm,max_nm,mean_nm,std_nm,mean_minus_sb_nm" }
  for _, name in ipairs(schemes) do
    local res = run.results[name]
    for _, s in ipairs(res.metrics._info.signals) do
      local pe, pe0 = res.metrics[s].PE, res.metrics[s].PE0
      csv[#csv + 1] = ("%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g"):format(name, s, pe.min * 1e9, pe.max * 1e9, pe.mean * 1e9,
        pe.std * 1e9, pe0 and pe0.mean * 1e9 or 0)
    end
  end
  r:para("- `%s`: `%s`: Table 6 for every signal (nm or nrad); %s: every metric of each run.", run.inst.stage,
    study.write(ctx, study.instance_file(run.inst, "table6.csv"), table.concat(csv, "\n") .. "\n"),
    run.inst.csv and ("`sweeps/%sschemes.csv`"):format(run.inst.csv) or "`sweeps/<scheme>.csv`")
end
study.finish(ctx, r)
