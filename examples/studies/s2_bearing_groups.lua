-- S2 (docs/STUDIES.md; paper §3.2, Figs. 10-16, Tables 2-3): aerostatic bearing
-- group configurations — a) group centres relative to the CoMs (Table 2),
-- b) group stiffness (Table 3), c) constant versus nonlinear bearing models,
-- with preload and film-thickness errors and three nonlinear models of equal
-- rated stiffness.
--   nanostage study S2 [--quick] [-o DIR]
local study = require "nanostage.study"
local report = require "nanostage.report"
local plot = require "nanostage.plot"
local rule = require "nanostage.rule"

local ns = require "nanostage"
local ctx = study.context "S2"
local function mmv(list)
  local out = {}
  for i, v in ipairs(list) do out[i] = ("%g mm"):format(v) end
  return out
end
local offs = ctx.quick and { 0, 10 } or { -10, -5, 0, 5, 10 }

-- a) the group centres
local A_ROWS = {}
for _, p in ipairs { { "|Δx_bbv|", "bb_v.dx" }, { "|Δy_bbv|", "bb_v.dy" }, { "|Δx_bbh|", "bb_h.dx" },
                     { "|Δz_bbh|", "bb_h.dz" }, { "|Δx_bsv|", "bs_v.dx" }, { "|Δy_bsv|", "bs_v.dy" },
                     { "|Δx_bsh|", "bs_h.dx" }, { "|Δy_bsh|", "bs_h.dy" }, { "|Δz_bsh|", "bs_h.dz" } } do
  A_ROWS[#A_ROWS + 1] = { name = p[1], path = p[2], values = mmv(offs) }
end
local PAPER2_MD = [[
| offset ↓ | e_x | e_y | e_θz | e_z | e_θx | e_θy | e_mx | e_my | e_mθz |
|---|---|---|---|---|---|---|---|---|---|
| \|Δx_bsv\| | SB↓ | | | SB↓ Scw↓ Sca↓ (Sca minimal near Δx_bsv ≈ 10 mm) | | SB↓ | SB↓ | | SB↓ St↓ |
| \|Δy_bsv\| | | SB↓ | | SB↓ St↓ | SB↓ | | | SB↓ | SB↓ Sca↓ Scw↓ |
| \|Δy_bsh\| | | PE↓ | Sca↓ Scw↓ | | | | (Δy_bsh↓) Sca↑ | Sca↓ | |
| \|Δz_bsh\| | | | | Sca↓ Scw↓ | | Sca↓ | Sca↓ | St↑ | Sca↓ |]]
local PAPER2 = {
  ["|Δx_bsv|"] = { e_x = "SB↓", e_z = "SB↓ Scw↓ Sca↓", e_thy = "SB↓", e_mx = "SB↓", e_mthz = "SB↓ St↓" },
  ["|Δy_bsv|"] = { e_y = "SB↓", e_z = "SB↓ St↓", e_thx = "SB↓", e_my = "SB↓", e_mthz = "SB↓ Sca↓ Scw↓" },
  ["|Δy_bsh|"] = { e_y = "PE↓", e_thz = "Sca↓ Scw↓", e_mx = "Sca↑", e_my = "Sca↓" },
  ["|Δz_bsh|"] = { e_z = "Sca↓ Scw↓", e_thy = "Sca↓", e_mx = "Sca↓", e_my = "St↑", e_mthz = "Sca↓" },
}


-- b) stiffness: the bearing product of one group (4, 5, 6 bar), ordered by the group's rated pad stiffness
local bearings = ctx.quick and { "orifice_40mm_5bar", "orifice_40mm_6bar" }
  or { "orifice_40mm_4bar", "orifice_40mm_5bar", "orifice_40mm_6bar" }
local function group_k(prefix)
  return function(case)
    local s, n = 0, 0
    for _, p in ipairs(case.equilibrium.pads) do
      if p.name:sub(1, #prefix) == prefix then s, n = s + p.stiffness, n + 1 end
    end
    return n > 0 and s / n or nil
  end
end
local B_ROWS = {
  { name = "K_bbv", path = "bb_v.bearing", values = bearings, direction = "increasing", value = group_k "AB_bb_v" },
  { name = "K_bbh", path = "bb_h.bearing", values = bearings, direction = "increasing", value = group_k "AB_bb_h" },
  { name = "K_bsv", path = "bs_v.bearing", values = bearings, direction = "increasing", value = group_k "AB_bs_v" },
  { name = "K_bsh", path = "bs_h.bearing", values = bearings, direction = "increasing", value = group_k "AB_bs_h" },
}
local PAPER3_MD = [[
| stiffness ↑ | e_x | e_y | e_θz | e_z | e_θx | e_θy | e_mx | e_my | e_mθz |
|---|---|---|---|---|---|---|---|---|---|
| K_bsv | AL↓ | St↓ SB↓ | Scw↓ | St↓ | St↓ SB↓ | Sca↓ Scw↓ SB↓ | Sca↓ Scw↓ SB↓ | St↓ SB↓ | SS↓ SB↓ |
| K_bsh | AL↓ | PE↓ | SS↓ SB↓ | | | Scw↓ | Scw↓ St↓ | Scw↓ St↓ | |]]
local PAPER3 = {
  K_bsv = { e_x = "AL↓", e_y = "St↓ SB↓", e_thz = "Scw↓", e_z = "St↓", e_thx = "St↓ SB↓", e_thy = "Sca↓ Scw↓ SB↓",
            e_mx = "Sca↓ Scw↓ SB↓", e_my = "St↓ SB↓", e_mthz = "SS↓ SB↓" },
  K_bsh = { e_x = "AL↓", e_y = "PE↓", e_thz = "SS↓ SB↓", e_thy = "Scw↓", e_mx = "Scw↓ St↓", e_my = "Scw↓ St↓" },
}

-- c) constant vs nonlinear, with preload and film-thickness errors, and the equal-stiffness trio on AB_bs_v
-- the trio on AB_bs_h, each at its rated gap (library comments: equal rated stiffness 19.05 N/µm)
local TRIO = {
  { "A: 4 bar at its stiffness peak", "s2c_orifice_4bar_peak", "8.2593 um" },
  { "B: 6 bar, falling branch", "s2c_orifice_6bar", "10.8715 um" },
  { "C: porous 5 bar, falling branch", "s2c_porous_5bar", "8.2407 um" },
}
local variants = {
  { "nonlinear", {} }, { "constant", { ["pads.model"] = "constant" } },
  { "nonlinear, preload errors", { ["bb_v.preload_error"] = "15 N", ["bs_v.preload_error"] = "15 N" } },
  { "constant, preload errors", { ["pads.model"] = "constant", ["bb_v.preload_error"] = "15 N", ["bs_v.preload_error"] = "15 N" } },
  { "nonlinear, AB_bs_h film error", { ["bs_h.gap_error"] = "2 um" } },
  { "constant, AB_bs_h film error", { ["pads.model"] = "constant", ["bs_h.gap_error"] = "2 um" } },
}
for i, tr in ipairs(TRIO) do
  local set = { ["bs_h.bearing"] = tr[2], ["bs_h.gap"] = tr[3] }
  variants[#variants + 1] = { tr[1], set }
  if i == 1 then -- the constant equivalents of the three are the same spring: A's is the one compared against
    local cset = { ["pads.model"] = "constant" }
    for k, v in pairs(set) do cset[k] = v end
    variants[#variants + 1] = { tr[1] .. ", constant", cset }
  end
end

-- the closed-loop variant (base on its isolators, each stage's servo): the full study runs the open loop's
-- design factors and model comparisons; a case that touches down is a result, listed in the report
-- (on htype_reference +10 mm of Δy_bsh makes the AB_bs_h pads touch down in closed loop at t ≈ 1.19 s, 4 bar pads
-- on AB_bs_h at t ≈ 0.12 s, the trio's pad A at t ≈ 0.14 s). Quick mode: 0 and the −10 mm extreme, the
-- reference and the stiffest bearing, the plain and the film-error model pairs.
local coffs = ctx.quick and { -10, 0 } or offs
local cbearings = ctx.quick and { "orifice_40mm_5bar", "orifice_40mm_6bar" } or bearings
local cvariants = {}
for _, v in ipairs(variants) do
  if not (ctx.quick and (v[1]:match ":" or v[1]:match "preload")) then cvariants[#cvariants + 1] = v end
end
local g1 = {}
for _, row in ipairs(A_ROWS) do study.add_loops(g1, row, mmv(coffs), { prefix = "A ", closed_prefix = "cA " }) end
for _, row in ipairs(B_ROWS) do study.add_loops(g1, row, cbearings, { prefix = "B ", closed_prefix = "cB " }) end
local g2 = {
  { name = "C", variants = variants, csv = "models.csv" },
  { name = "cC", variants = cvariants, set = study.CLOSED, cost = 1.7, suffix = ", closed loop", csv = "closed_models.csv" },
}
-- each instance (study.INSTANCES): the same sweeps, its CSVs under its prefix
local runs = {}
for _, inst0 in ipairs(study.INSTANCES) do
  local inst = study.quick_open(ctx, inst0) -- (quick mode: htype_paper's closed loop in the full study only)
  local stage = ns.stage(inst.stage)
  -- (a case that touches down is a result: it is left out of its trend and listed in the report)
  local b1 = study.batch(ctx, stage, study.instance_groups(inst, g1, { csv = "groups.csv", tolerate = true }))
  local gi = g2
  if ctx.quick and inst.csv then
    -- (quick mode, a second instance: only the plain and the film-error pairs, as the closed-loop quick set; the
    -- preload pair and the trio in the full study)
    local qv = {}
    for _, v in ipairs(variants) do
      if not (v[1]:match ":" or v[1]:match "preload") then qv[#qv + 1] = v end
    end
    gi = { { name = "C", variants = qv, csv = "models.csv" } }
  end
  local g, o = study.instance_groups(inst, gi, { series = true, csv = "all_models.csv", tolerate = true,
    tag = "decay, samples",
    -- the decay rates of every case; plain samples of the pair the difference figure subtracts
    extract = function(run, _, case)
      local sg = study.signals(run)
      return { decay = study.decay(run, sg),
               samples = (case.label == "nonlinear" or case.label == "constant") and study.samples(run, sg, 4) or nil }
    end })
  local b2 = study.batch(ctx, stage, g, o)
  local function tables(pre)
    if not b1[pre .. "A " .. A_ROWS[1].name] then return nil end
    local tA_, rA = study.trend_of(b1, pre .. "A ", A_ROWS)
    local tB_, rB = study.trend_of(b1, pre .. "B ", B_ROWS, { groups = { "Sca", "Scw", "St", "PE", "SB", "SS", "AL" } })
    local CC = {}
    for _, c in ipairs(b2[pre .. "C"].cases) do CC[(c.label:gsub(", closed loop$", ""))] = c end
    return tA_, rA, tB_, rB, CC
  end
  local failed = {}
  for _, grp in pairs(b1) do
    for _, f in ipairs(grp.failed) do failed[#failed + 1] = ("%s: %s"):format(f.label, f.message) end
  end
  table.sort(failed)
  local run = { inst = inst, b2 = b2, failed = failed, op_dz = stage:get "operating_point.dz", bs_h_dz = stage:get "bs_h.dz",
                dz_fx = stage:get "drive.x.dz", dz_fy = stage:get "drive.y.dz" }
  run.tA, run.resA, run.tB, run.resB, run.C = tables ""
  run.tAc, run.resAc, run.tBc, run.resBc, run.Cc = tables "c"
  local sfx = inst.csv and ("_" .. inst.csv:gsub("_$", "")) or ""
  study.write_trends(ctx, run.tA, run.tAc, sfx)
  study.write_trends(ctx, run.tB, run.tBc, "_stiffness" .. sfx)
  runs[#runs + 1] = run
end

-- ---- the report ------------------------------------------------------------
local r = report.new "S2 Aerostatic bearing group configurations (paper §3.2, Figs. 10-16, Tables 2-3)"
r:section "Setup"
r:para("Two stages (docs/STUDIES.md, \"Two instances\"): %s; scan–step–scan, open loop, base clamped, no flatness "
  .. "error or floor vibration. "
  .. "a) Each group centre swept alone over %s mm (the five the paper finds without effect over −10, 0, 10 mm). b) Each group's bearing product over %s (its rated pad "
  .. "stiffness, from the static equilibrium, orders the sweep). c) `pads.model = nonlinear` against `constant` "
  .. "(each pad's constant-stiffness equivalent at its rated gap), then with magnet and vacuum preload errors of "
  .. "+15 N per pad (AB_bb_v, AB_bs_v), with a +2 µm error of the AB_bs_h clearance, and with three nonlinear "
  .. "AB_bs_h pads of equal rated stiffness 19.05 N/µm (the library's S2c trio, each at its rated film thickness "
  .. "bs_h.gap = h_r; AB_bs_h is the group our stage's errors run through, see b).%s",
  study.instances_text(), table.concat(offs, ", "), table.concat(bearings, ", "),
  ctx.quick and " Quick mode: two values per sweep." or "")
r:para("On `%s` each swept value replaces the stage's own: its AB_bs_h pads sit %.0f mm below the slider's CoM "
  .. "(bs_h.dz = %.0f mm, the guide faces' mid-height), so the Δz_bsh row moves them to within ±10 mm of the CoM, as "
  .. "the paper's sweep does on its stage; the stage's other offsets (Δz_Fx = %.1f mm, Δz_Fy = %.0f mm) stay "
  .. "as they are. The group names and products are the template's, the same on both stages.", runs[2].inst.stage,
  -1e3 * runs[2].bs_h_dz, 1e3 * runs[2].bs_h_dz, 1e3 * runs[2].dz_fx, 1e3 * runs[2].dz_fy)
r:para("Closed-loop variant on both stages (docs/STUDIES.md: every study also runs closed loop, keeping the "
  .. "isolators): the same stages "
  .. "and design factors with `base.mount = isolated` and each stage's servo, " .. study.servos_text() .. " (PID on the interferometer-measured x, y "
  .. "and θz, docs/SERVO.md), each group centre over %s mm, the bearings %s, and %s. A case that does not finish "
  .. "(a touch-down) is a result of the design, listed with its stage's trends and left out of them.%s",
  table.concat(coffs, ", "), table.concat(cbearings, ", "),
  ctx.quick and "the plain and the film-error model pairs of c)" or "every model comparison of c), the trio included",
  ctx.quick and " Quick mode: 0 and the −10 mm extreme (the trend averages ±v; on `htype_reference` +10 mm of Δy_bsh "
    .. "touches down closed loop), the reference and the stiffest bearing." or "")

local sig = runs[1].tA.signals
local function trend_sections(run)
  local tA, tB, tAc, tBc, C = run.tA, run.tB, run.tAc, run.tBc, run.C
  local stage = run.inst.stage
  r:subsection(("`%s`: Table 2, group centres (a)"):format(stage))
  if #run.failed > 0 then
    r:para("Cases of a) and b) on `%s` that do not finish (left out of their trends; a touch-down is the design's "
      .. "answer, not a solver failure): %s.", stage, table.concat(run.failed, "; "))
  end
  study.trend_section(r, tA, "offset", PAPER2_MD, PAPER2)
  r:subsection(("`%s`: Table 3, group stiffness (b)"):format(stage))
  local kr = {}
  for _, row in ipairs(B_ROWS) do
    local ks = {}
    for _, c in ipairs(run.resB[row.name].cases) do
      ks[#ks + 1] = ("%s %.1f N/µm"):format(c.values[row.path], row.value(c) * 1e-6)
    end
    kr[#kr + 1] = { row.name, table.concat(ks, "; ") }
  end
  r:table({ "group", "rated pad stiffness by bearing" }, kr)
  study.trend_section(r, tB, "stiffness", PAPER3_MD, PAPER3)
  r:subsection(("`%s`: constant versus nonlinear models (c)"):format(stage))
  local crow = {}
  for _, g in ipairs { "Sca", "Scw", "St", "PE" } do
    for _, s in ipairs(sig) do
      local a, b = study.value(C.nonlinear.metrics, s, g, "maxabs"), study.value(C.constant.metrics, s, g, "maxabs")
      if a and b and math.max(a, b) > 1e-11 then
        crow[#crow + 1] = { g, study.label(s), study.fmt(a, s), study.fmt(b, s), study.fmt(a - b, s) }
      end
    end
  end
  r:table({ "phase", "signal", "nonlinear max|e|", "constant max|e|", "difference" }, crow)
  r:subsection(("`%s`, closed loop"):format(stage))
  if not tAc then
    study.closed_not_run(r, run.inst)
    return
  end
  r:para "Table 2 (group centres):"
  run.cdiffA = select(2, study.closed_trend_section(r, tA, tAc, "offset", PAPER2))
  r:para "Table 3 (group stiffness):"
  run.cdiffB = select(2, study.closed_trend_section(r, tB, tBc, "stiffness", PAPER3))
end

-- closed loop: what the servo and the isolated base change, finding by finding (the numbers come with the finding)
local function same(f, o, yes, no) return f.result == o.result and yes or no end
-- what changed between the loops, in the rule's own numbers: "Open loop (a) 6, (b) 2; closed loop (a) 6, (b) 0."
local function moved(f, o)
  local function nums(x)
    local out = {}
    for i, c in ipairs(x.checks or {}) do out[i] = ("(%s) %s"):format(string.char(96 + i), rule.show(c, c[2])) end
    return table.concat(out, ", ")
  end
  return ("Open loop %s; closed loop %s."):format(nums(o), nums(f))
end
local CL_WHY = {
  function(f, o) return same(f, o, "The servo does not remove these paths: the x and y commands are still reacted on the "
    .. "beam and through the flexure's lever arm, and the isolated base adds its own rocking under the reactions, so "
    .. "Δx_bbh and Δx_bsh still change many cells.", "The loop changes which of the beam's paths reach O_t.") end,
  function(f, o) return same(f, o, "The static tilt is in the guided directions (z, θx, θy), which the servo does not "
    .. "control, so SB still carries these offsets; the x and y integrators remove only the tilt's x/y part.",
    "The integrators remove the static x/y part of the tilt, which moves the weight of the trend.") end,
  function(f, o) return same(f, o, "The slider's x inertia force during the scan acceleration still acts on the "
    .. "off-centre AB_bs_h group; the servo acts at the drive points and cannot cancel the moment at the pads.",
    "The servo's own forces change the moment the pads see in the scan acceleration.") end,
  function(f, o) return f.result ~= "not reproduced" and "Closed loop the y loop gives y a compliant path." or "Closed loop y is no longer numerically zero (the y loop follows the interferometer, which "
    .. "the yaw and the isolated base's motion disturb), but that error is the same with and without the offset, so "
    .. "it does not trend with |Δy_bsh|: the verdict " .. same(f, o, "stays.", "changes.") end,
  function(f, o) return same(f, o, "The beam's bearings still reach O_t only through AB_bs_h.",
    "The beam's bearings now matter through the loop.") end,
  function(f, o) return same(f, o, "", moved(f, o)) end,
  function(f, o) return same(f, o, "The bearing model acts in the pads, below the loop; the servo changes the scale of "
    .. "the peaks, not which model gives the smaller one.", "The loop changes which model has the smaller peaks.") end,
  function(f, o) return same(f, o, "The working-phase vibrations are the pads' modes, which the servo does not damp "
    .. "(it controls x, y, θz at 50–150 Hz, below the pad modes of 240 Hz and higher).", moved(f, o)) end,
  function(f, o) return f.result == "not available" and "" or same(f, o, "As open loop, one kind of error (the AB_bs_h clearance) widens the gap and the "
    .. "other (preloads of AB_bb_v, AB_bs_v) does not.", "The loop changes which error separates the models.") end,
  function(f, o) return f.result == "not available" and ""
    or not (f.checks and f.checks[1][1] == "pads of the trio whose run reaches the end") and same(f, o, "", "The loop changes the ranking.")
    or "Open loop the comparison ran; closed loop the pad rated at its stiffness peak does not survive "
    .. "the run, so the trio cannot be compared, which answers the design question: that pad is the worst choice here." end,
}
local CUR -- the run (instance) being judged
local function findings(tA, tB, resA, resB, C, closed)
local out = {}
local r = { finding = function(_, f) out[#out + 1] = f end }
local function arrows(t, name)
  for _, row in ipairs(t.rows) do
    if row.name == name then
      local n, groups = 0, {}
      for _, s in ipairs(t.signals) do
        for _, g in ipairs(t.groups) do
          local sym = row.cells[s][g].symbol
          if sym ~= "—" then n = n + 1; groups[g] = (groups[g] or 0) + 1 end
        end
      end
      return n, groups
    end
  end
  return 0, {}
end
local function cells(t) return #t.signals * #t.groups end
do
  local parts, quiet = {}, 0
  for _, n in ipairs { "|Δx_bbv|", "|Δy_bbv|", "|Δx_bbh|", "|Δz_bbh|", "|Δx_bsh|" } do
    local k = arrows(tA, n)
    if k == 0 then quiet = quiet + 1 end
    parts[#parts + 1] = ("%s %d"):format(n, k)
  end
  local why = {}
  if arrows(tA, "|Δx_bsh|") > 0 then
    why[#why + 1] = "Δx_bsh moves the slider's CoM off the AB_bs_h group centre and the beam's centre line, so the y "
      .. "motor's force on the slider and its reaction on the beam (the stator) form a yaw moment F_y·Δx_bsh in every "
      .. "step, which rings the beam's flexure-yaw mode and the slider's yaw (θz, and x through the Abbe arm)"
  end
  if arrows(tA, "|Δx_bbh|") > 0 then
    why[#why + 1] = "Δx_bbh moves the carrier, and with it the flexure, off the beam's CoM in x, so the flexure's "
      .. "y reaction during the beam's yaw ringing acts with a lever arm; the beam-carrier yaw mode then couples to x"
  end
  r:finding { paper = "§3.2.2", quote = "Δx_{bbv}, Δy_{bbv}, Δx_{bbh}, Δz_{bbh}, and Δx_{bsh} do not have a substantial "
      .. "effect on system dynamic errors.",
    checks = { { "offsets of the five whose Table 2 row has no substantial cell", quiet, ">=", 5, fmt = "count",
      at = "substantial cells: " .. table.concat(parts, ", ") } },
    partly = { { "offsets of the five whose Table 2 row has no substantial cell", quiet, ">=", 3, fmt = "count" } },
    reason = #why > 0 and ("Where our model disagrees: " .. table.concat(why, "; ") .. ". " .. (CUR.inst.csv
        and ("`%s` has the y motor's reaction on the beam by the paper's own description (§2.1), so the first path "
          .. "is the paper's stage's too; that its sweep shows no effect suggests a stiffer beam–slider yaw coupling "
          .. "or motor reaction path than ours (neither is printed)."):format(CUR.inst.stage)
        or "The paper's stage evidently does not have these paths (its motor reaction and flexure arrangement are not printed)."))
        or "The beam's groups reach O_t only through AB_bs_h." }
end
do
  local nx, gx = arrows(tA, "|Δx_bsv|")
  local ny, gy = arrows(tA, "|Δy_bsv|")
  local sb = (gx.SB or 0) + (gy.SB or 0)
  local c0 = study.case_at(resA["|Δx_bsv|"], "bs_v.dx", 0.01)
  r:finding { paper = "§3.2.2", quote = "Δx_{bsv} and Δy_{bsv} mainly affect static balance errors and static "
      .. "measurement result errors",
    checks = { { "SB cells with a substantial change in the Δx_bsv and Δy_bsv rows", sb, ">=", 2, fmt = "count" },
      { "share of SB among the two rows' substantial cells", nx + ny > 0 and sb / (nx + ny) or 0, ">=", 1 / 3,
        fmt = "pct", at = ("%d of %d"):format(sb, nx + ny) } },
    partly = { { "SB cells with a substantial change in the Δx_bsv and Δy_bsv rows", sb, ">=", 2, fmt = "count" } },
    reason = ("With Δx_bsv = 10 mm the slider's weight sits off the vacuum-preloaded pad group's centre and tilts it "
      .. "at rest: SB of e_θy %s, e_x %s (the tilt times the %.0f mm height of O_t above the slider's CoM).")
      :format(c0 and study.fmt(c0.metrics.e_thy.SB.mean, "e_thy") or "—", c0 and study.fmt(c0.metrics.e_x.SB.mean, "e_x") or "—",
        1e3 * CUR.op_dz) }
end
do
  local _, gy = arrows(tA, "|Δy_bsh|")
  local _, gz = arrows(tA, "|Δz_bsh|")
  r:finding { paper = "§3.2.2", quote = "Δy_{bsh} and Δz_{bsh} affect dynamic errors in the acceleration and "
      .. "deceleration phases of scanning movements.",
    checks = { { "Sca cells with a substantial change in the Δy_bsh row", gy.Sca or 0, ">=", 1, fmt = "count" },
      { "Sca cells with a substantial change in the Δz_bsh row", gz.Sca or 0, ">=", 1, fmt = "count" } },
    reason = "The x inertia force of the slider acts at its CoM and is reacted by the AB_bs_h pads: a group centre off "
      .. "the CoM in y or z turns it into a yaw or pitch moment during every scan acceleration." }
  local pe = nil
  for _, row in ipairs(tA.rows) do if row.name == "|Δy_bsh|" then pe = row.cells.e_y.PE end end
  local ey = 0
  for _, c in ipairs(resA["|Δy_bsh|"].cases) do ey = math.max(ey, c.metrics.e_y.AL.maxabs) end
  r:finding { paper = "§3.2.2", quote = "Δy_{bsh} ≠ 0 is one of the main reasons for the increasing positioning error "
      .. "in y direction.",
    checks = { { "trend of e_y's PE peak as |Δy_bsh| decreases (Table 2 cell)", pe and pe.symbol or "—", "==", "↓", fmt = "name" } },
    reason = ("The largest |e_y| anywhere in the sweep is %s. %s"):format(study.fmt(ey, "e_y"), ey < 1e-11
        and "In our instance nothing moves the slider along y relative to its ideal position: the y motor pushes "
          .. "the slider through its CoM and the y errors stay at round-off whatever the AB_bs_h centre; the "
          .. "paper's y positioning error needs a compliant y path (e.g. a y-motor stiffness or an off-axis y "
          .. "reaction) that the reference stage does not have."
        or ((pe and pe.symbol == "↓") and "The off-centre AB_bs_h group turns the slider's yaw into a y motion at O_t."
          or ("y moves here, but e_y's settle-window peak does not follow |Δy_bsh|: what moves y in `%s` does not "
            .. "pass through the AB_bs_h group's y centre (a likely source, not isolated here: the y force acting "
            .. "%.0f mm above the slider's CoM, Δz_Fy, which rolls the slider in every step).")
            :format(CUR.inst.stage, 1e3 * CUR.dz_fy))) }
end
do
  local nv = arrows(tB, "K_bbv")
  local nh = arrows(tB, "K_bbh")
  r:finding { paper = "§3.2.2", quote = "K_{bbv} and K_{bbh} have minimal influence on dynamic accuracy.",
    checks = { { "share of the K_bbv row's cells with a substantial change", nv / cells(tB), "<", 0.10, fmt = "pct",
        at = ("%d of %d"):format(nv, cells(tB)) },
      { "share of the K_bbh row's cells with a substantial change", nh / cells(tB), "<", 0.10, fmt = "pct",
        at = ("%d of %d"):format(nh, cells(tB)) } },
    reason = "The beam's bearings set the beam's modes, which reach the slider only through the AB_bs_h pads." }
  local down = { K_bsv = 0, K_bsh = 0 }
  for _, name in ipairs { "K_bsv", "K_bsh" } do
    for _, row in ipairs(tB.rows) do
      if row.name == name then
        for _, s in ipairs(tB.signals) do
          for _, g in ipairs { "Sca", "Scw", "St" } do
            if row.cells[s][g].symbol:match "↓" then down[name] = down[name] + 1 end
          end
        end
      end
    end
  end
  local ez = 0
  for _, c in ipairs(resB.K_bsv.cases) do ez = math.max(ez, c.metrics.e_z.AL.maxabs, c.metrics.e_thx.AL.maxabs, c.metrics.e_thy.AL.maxabs) end
  r:finding { paper = "§3.2.2", quote = "Increasing K_{bsv} and K_{bsh} reduces not only the errors in the stepping "
      .. "motion and the acceleration and deceleration phases of the scanning motions, but also the vibrations during "
      .. "the working phases in the scanning motions",
    checks = { { "Sca/Scw/St cells of the K_bsv row falling as the stiffness rises", down.K_bsv, ">=", 2, fmt = "count" },
      { "Sca/Scw/St cells of the K_bsh row falling as the stiffness rises", down.K_bsh, ">=", 2, fmt = "count" } },
    partly = { { "such cells of both rows together", down.K_bsv + down.K_bsh, ">=", 2, fmt = "count" } },
    reason = ("K_bsh stiffens the slider's yaw and x support on the beam, so the same inertia forces give smaller "
      .. "deflections. %s"):format(down.K_bsv < 2 and ("AB_bs_v carries the slider in z, θx and θy (largest "
        .. "|e_z|, |e_θx|, |e_θy| in the K_bsv sweep: " .. study.fmt(ez, "e_z") .. "); " .. (CUR.inst.csv
          and "here they are excited, but a stiffer AB_bs_v does not lower two Sca/Scw/St peaks."
          or "the symmetric reference stage does not excite them; in the paper's stage, with its offsets, they are "
            .. "excited. With the offsets of S5 this changes (see S5).")) or "") }
end
do
  -- nonlinear vs constant: a peak counts as smaller (larger) when it differs by more than 1 % and 0.5 nm/nrad
  -- (ten times what a kernel fix of < 0.05 nm could move)
  local function differs(a, b) return math.abs(a - b) > math.max(0.01 * math.max(a, b), 5e-10) end
  local smaller, larger, n1, n2 = 0, 0, 0, 0
  local diffs, vdiffs = {}, {}
  for _, s in ipairs(sig) do
    for _, g in ipairs { "Sca", "St" } do
      local a, b = study.value(C.nonlinear.metrics, s, g, "maxabs"), study.value(C.constant.metrics, s, g, "maxabs")
      if a and b and math.max(a, b) > 1e-11 then
        n1 = n1 + 1
        if a < b and differs(a, b) then smaller = smaller + 1 end
        diffs[#diffs + 1] = math.abs(a - b)
      end
    end
    local a, b = study.value(C.nonlinear.metrics, s, "Scw", "std"), study.value(C.constant.metrics, s, "Scw", "std")
    if a and b and math.max(a, b) > 1e-11 then
      n2 = n2 + 1
      if a > b and differs(a, b) then larger = larger + 1 end
      vdiffs[#vdiffs + 1] = math.abs(a - b)
    end
  end
  local function range(v)
    table.sort(v)
    return #v > 0 and ("%.3g–%.3g nm or nrad"):format(v[1] * 1e9, v[#v] * 1e9) or "—"
  end
  r:finding { paper = "§3.2.2", quote = "During the stepping motion and acceleration and deceleration phases of scanning "
      .. "motions, the maximum errors corresponding to the nonlinear stiffness model are slightly smaller than the ones "
      .. "corresponding to the constant stiffness model, and the difference is about 5–200 nm/rad.",
    checks = { { "share of the Sca/St peaks where the nonlinear model's is smaller (by > 1 % and > 0.5 nm)",
      n1 > 0 and smaller / n1 or 0, ">", 0.5, fmt = "pct", at = ("%d of %d"):format(smaller, n1) } },
    partly = { { "such peaks", smaller, ">=", 1, fmt = "count" } },
    reason = ("Differences of the peaks %s. At the rated gap the two models have the same force and stiffness; they "
      .. "part only as the gap moves, where the Richards curve stiffens on one side and softens on the other.%s")
      :format(range(diffs), smaller <= n1 / 2 and " In our instance the pads run near their stiffness peak (7–9 µm), "
        .. "where the curve is flattest, so the nonlinear model is softer on both sides and its peaks are not smaller." or "") }
  -- decay of the working-phase vibration: the envelope decay rates of both models, signal by signal
  local ratios, listed = {}, {}
  local dn, dc = C.nonlinear.extra and C.nonlinear.extra.decay, C.constant.extra and C.constant.extra.decay
  for _, s in ipairs(sig) do
    local a, b = dn and dn[s], dc and dc[s]
    -- only vibrations that decay visibly under the constant model: the envelope falls by a third over 0.4 s
    if a and b and b > 1.0 then
      ratios[#ratios + 1] = a / b
      listed[#listed + 1] = ("%s %.3g/%.3g"):format(study.label(s), a, b)
    end
  end
  table.sort(ratios)
  local median = #ratios > 0 and (#ratios % 2 == 1 and ratios[(#ratios + 1) // 2]
    or 0.5 * (ratios[#ratios // 2] + ratios[#ratios // 2 + 1])) or nil
  r:finding { paper = "§3.2.2", quote = "During the working phases of scanning movements, the vibrations corresponding to "
      .. "the nonlinear stiffness model are larger than the ones corresponding to the constant stiffness model [...] the "
      .. "bearing stiffness fluctuates constantly, thereby slowing the vibration attenuation.",
    checks = { { "share of the signals whose Scw std is larger with the nonlinear model (by > 1 % and > 0.5 nm)",
        n2 > 0 and larger / n2 or 0, ">", 0.5, fmt = "pct", at = ("%d of %d"):format(larger, n2) },
      { "median over the signals of the nonlinear/constant envelope decay rate in Scw", median, "<", 0.9, fmt = "num",
        at = #listed > 0 and ("σ nonlinear/constant in 1/s: " .. table.concat(listed, ", ")) or "no signal decays visibly" } },
    reason = ("Differences of the Scw std %s. The decay rate σ is the slope of log(peak) over 8 windows of each working "
      .. "phase (the vibration less its trend line; study.decay); signals whose constant-model vibration does not decay "
      .. "(σ ≤ 1/s) are left out."):format(range(vdiffs)) }
  -- errors make the models differ more
  local function gap(a, b) return (study.largest_difference(a, b, sig, { "Sca", "Scw", "St", "PE", "SB" })) end
  local Q1 = "If errors exist in preloading forces or initial film thicknesses, then the operating stiffness of aerostatic "
    .. "bearing groups will exhibit a large deviation from the rated value [...] the difference between the error "
    .. "results corresponding to the constant and nonlinear stiffness models will become more obvious than before"
  local Q2 = "even if the rated operating stiffness is the same, the system dynamic errors caused by different nonlinear "
    .. "stiffness characteristics may differ. The error results of Model 1 are close to the results of the constant model."
  local CLAIM2 = "The three pads of equal rated stiffness give different errors, and A (rated at its stiffness peak, "
    .. "the paper's Model 1) is the closest to the constant model."
  if not C["nonlinear, preload errors"] then
    local msg = "quick mode runs these comparisons in the full study only"
    r:finding { paper = "§3.2.2", quote = Q1, na = msg }
    r:finding { paper = "§3.2.2", quote = Q2, claim = CLAIM2, na = msg }
    return out
  end
  local d0 = gap(C.nonlinear, C.constant)
  local dp = gap(C["nonlinear, preload errors"], C["constant, preload errors"])
  local dg = gap(C["nonlinear, AB_bs_h film error"], C["constant, AB_bs_h film error"])
  r:finding { paper = "§3.2.2", quote = Q1,
    checks = { { "largest |nonlinear − constant| with +15 N preload errors / without errors", d0 > 0 and dp / d0 or 0,
        ">=", 1.1, fmt = "ratio", at = ("%.3g against %.3g nm/nrad"):format(dp * 1e9, d0 * 1e9) },
      { "the same with a +2 µm AB_bs_h clearance error / without errors", d0 > 0 and dg / d0 or 0, ">=", 1.1,
        fmt = "ratio", at = ("%.3g against %.3g nm/nrad"):format(dg * 1e9, d0 * 1e9) } },
    reason = "An error moves the pads away from the gap where the constant equivalent was taken, so the constant model "
      .. "keeps the rated stiffness while the nonlinear one follows its curve; the AB_bb_v/AB_bs_v preloads hardly "
      .. "matter here, as in b)." }
  -- the trio
  local missing = {}
  for _, f in ipairs(closed and CUR.b2.cC.failed or {}) do missing[#missing + 1] = ("%s: %s"):format(f.label, f.message) end
  if #missing > 0 then
    r:finding { paper = "§3.2.2", quote = Q2, claim = CLAIM2,
      checks = { { "pads of the trio whose run reaches the end", 3 - #missing, ">=", 3, fmt = "count",
        at = table.concat(missing, "; ") } },
      reason = "A likely reason (not isolated here): the pad rated at its stiffness peak has the smallest reserve "
        .. "against a gap change in an opposed pair (the pair softens either way), and on the isolated base with the "
        .. "servo's forces the AB_bs_h gap closes." }
    return out
  end
  if not (C[TRIO[2][1]] and C[TRIO[3][1]] and C[TRIO[1][1] .. ", constant"]) then
    r:finding { paper = "§3.2.2", quote = Q2, claim = CLAIM2, na = "closed loop only pad A runs (B and C are left out for time)" }
    return out
  end
  local parts, best, bestd, worst, worstd = {}, nil, math.huge, nil, -1
  for _, tr in ipairs(TRIO) do
    local d = gap(C[tr[1]], C[TRIO[1][1] .. ", constant"])
    parts[#parts + 1] = ("%s %.3g"):format(tr[1]:sub(1, 1), d * 1e9)
    if d < bestd then best, bestd = tr[1], d end
    if d > worstd then worst, worstd = tr[1], d end
  end
  local spread = gap(C[TRIO[1][1]], C[TRIO[2][1]])
  r:finding { paper = "§3.2.2", quote = Q2, claim = CLAIM2,
    checks = { { "largest difference between pads A and B / the closest pad's difference from the constant model",
        bestd > 0 and spread / bestd or math.huge, ">=", 0.10, fmt = "pct", at = ("%.3g nm/nrad"):format(spread * 1e9) },
      { "the pad closest to the constant model", best:sub(1, 1), "==", "A", fmt = "name",
        at = ("farthest: %s; largest |nonlinear − constant| in nm/nrad: %s"):format(worst:sub(1, 1), table.concat(parts, ", ")) } },
    reason = (best == TRIO[1][1] and "At the stiffness peak dk/dh = 0, so the first correction to the constant model vanishes."
        or worst == TRIO[1][1] and ("Here %s is the closest and %s the farthest. The paper's argument (dk/dh = 0 at the peak) holds for a single "
          .. "pad; AB_bs_h is an opposed pair whose gaps move in opposite directions, so the first-order terms cancel in "
          .. "the pair and the second-order one, k''(h)·δ², decides — and it is largest (most negative: the pair "
          .. "softens either way) at the peak."):format(best:sub(1, 1), worst:sub(1, 1))
        or ("Here %s is the closest and %s the farthest; A, rated at its stiffness peak, is neither. In the opposed "
          .. "AB_bs_h pair the first-order terms cancel and the second-order one decides, which is largest at the peak "
          .. "only for small gap changes; where the gaps move further, the curves' shapes away from h_r decide. Which of "
          .. "this stage's gap motions changes the ranking is not isolated here."):format(best:sub(1, 1), worst:sub(1, 1))) .. " The three constant "
      .. "equivalents on AB_bs_h are the same spring, so each pad is compared with A's." }
end
return out
end
-- the findings of each instance, open and closed loop, and the paper's arrows
for _, run in ipairs(runs) do
  CUR = run
  run.open_f = findings(run.tA, run.tB, run.resA, run.resB, run.C, false)
  if run.tAc then run.closed_f = findings(run.tAc, run.tBc, run.resAc, run.resBc, run.Cc, true) end
  run.tot = study.add_totals(select(2, study.compare_trends(run.tA, PAPER2)), select(2, study.compare_trends(run.tB, PAPER3)))
  run.ctot = run.tAc and study.add_totals(select(2, study.compare_trends(run.tAc, PAPER2)),
    select(2, study.compare_trends(run.tBc, PAPER3)))
end

r:section "Summary"
study.summary(r, runs, "Tables 2–3")

r:section "Trend table"
for _, run in ipairs(runs) do trend_sections(run) end

r:section "Findings"
for _, run in ipairs(runs) do
  CUR = run
  r:subsection(("`%s`"):format(run.inst.stage))
  for _, f in ipairs(run.open_f) do f.result = r:finding(f) end
  local tot = run.tot
  r:para("Tables 2 and 3 overall: %d of the paper's %d arrows reproduced with the same direction, %d opposite, %d with "
    .. "no substantial effect here, %d arrows only here.", tot.agree, tot.paper, tot.opposite, tot.missed, tot.extra)
  r:subsection(("`%s`, closed loop"):format(run.inst.stage))
  if run.closed_f then
    local ctot = run.ctot
    r:para("Each of the paper's findings judged by the same rule on the closed-loop runs (base isolated, `" .. run.inst.servo .. "`). "
      .. "Tables 2 and 3 closed loop: %d of the paper's %d arrows agree (open loop %d), %d opposite, %d without effect; of "
      .. "the cells with an arrow in either loop %d keep their symbol, %d change.", ctot.agree, ctot.paper, tot.agree,
      ctot.opposite, ctot.missed, run.cdiffA.same + run.cdiffB.same, run.cdiffA.changed + run.cdiffB.changed)
    study.closed_findings(r, run.open_f, run.closed_f, CL_WHY)
  else
    study.closed_not_run(r, run.inst)
  end
end

r:section "Figures"
local C, Cc, resA = runs[1].C, runs[1].Cc, runs[1].resA
study.figure(ctx, r, plot.time_history, { C.nonlinear, C.constant }, "fig13_models.png",
  { title = "S2c: nonlinear vs constant bearing models (Fig. 13)" },
  "Nonlinear against constant-stiffness bearing models, same rated operating point.")
study.figure(ctx, r, plot.difference, { C.nonlinear, C.constant }, "fig13_models_difference.png",
  { title = "S2c: nonlinear − constant bearing model, each error (Fig. 13)" },
  "The difference of the two models' errors, sample by sample (every 4th sample, 2.5 kHz): the part of Fig. 13 the "
    .. "overlaid curves hide.")
study.figure(ctx, r, plot.time_history, { C.nonlinear, C.constant }, "fig13_models_settle.png",
  { title = "S2c: nonlinear vs constant, the settle window after the step", xlim = study.settle_xlim(C.nonlinear) },
  "Zoom on the 0.5 s settle window: the positioning errors at their own scale.")
study.figure(ctx, r, plot.time_history, { Cc.nonlinear, Cc.constant }, "fig13_models_closed.png",
  { title = "S2c closed loop (isolated base, servo_150hz): nonlinear vs constant" },
  "Closed loop: nonlinear against constant-stiffness bearing models (base on its isolators, `servo_150hz`).")
study.figure(ctx, r, plot.time_history, { C["nonlinear, AB_bs_h film error"], C["constant, AB_bs_h film error"] },
  "fig15_film_error.png", { title = "S2c: +2 µm AB_bs_h clearance error (Fig. 15)" },
  "With an initial film-thickness error of the opposed AB_bs_h.")
local trio = {}
for _, tr in ipairs(TRIO) do trio[#trio + 1] = C[tr[1]] end
study.figure(ctx, r, plot.bars, trio, "fig16_trio.png", { title = "S2c: three nonlinear AB_bs_h pads of equal rated stiffness (Fig. 16)" },
  "Phase maxima of the three equal-stiffness nonlinear models.")
local bsv = study.pick(resA["|Δx_bsv|"].cases, function(c) return c.si["bs_v.dx"] >= 0 end)
study.figure(ctx, r, plot.bars, bsv, "bars_dx_bsv.png", { title = "S2a: phase maxima across Δx_bsv" },
  "Largest |error| per phase across Δx_bsv (SB: static balance).")
local P = runs[2]
study.figure(ctx, r, plot.difference, { P.C.nonlinear, P.C.constant }, "paper_fig13_models_difference.png",
  { title = "S2c htype_paper: nonlinear − constant bearing model, each error (Fig. 13)" },
  "`htype_paper`: the difference of the two models' errors, sample by sample (2.5 kHz).")
if P.C[TRIO[2][1]] then
  local ptrio = {}
  for _, tr in ipairs(TRIO) do ptrio[#ptrio + 1] = P.C[tr[1]] end
  study.figure(ctx, r, plot.bars, ptrio, "paper_fig16_trio.png",
    { title = "S2c htype_paper: three nonlinear AB_bs_h pads of equal rated stiffness (Fig. 16)" },
    "`htype_paper`: phase maxima of the three equal-stiffness nonlinear models.")
end

r:section "Data"
r:para "- `trend.csv`: Table 2 cells; `sweeps/<path>.csv`: every metric of every case; `sweeps/models.csv`: the model comparisons."
r:para "- `trend_stiffness.csv`: Table 3 cells; `trend_closed.csv`, `trend_stiffness_closed.csv`: the closed-loop Tables 2 and 3; `sweeps/closed_*.csv`: every metric of every closed-loop case."
r:para "- `htype_paper` (open loop): `trend_paper.csv`, `trend_stiffness_paper.csv`; `sweeps/paper_<path>.csv`, `sweeps/paper_models.csv`."
study.finish(ctx, r)
