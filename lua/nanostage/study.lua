-- The study-script helpers (examples/studies/*.lua; docs/STUDIES_GUIDE.md):
-- the context a study script gets (quick mode, report directory), batches of
-- sweeps, trend sections beside the paper's tables, figures, closed-loop
-- variants and the report's end. It sits on top of the package: the analysis
-- layer (nanostage.analysis, whose signal facts and metrics it also hands
-- out under the same names), sweep, trend and rule.
--   local study = require "nanostage.study"
--   local ctx, stage = study.context("S1", "htype_reference")
--   local res = study.batch(ctx, stage, { { name = "dx", path = "drive.y.dx", values = { "0 mm", "10 mm" } } })
--   print(study.fmt(res.dx.cases[1].metrics.e_x.St.maxabs, "e_x"))
local core = require "nanostage.core"
local analysis = require "nanostage.analysis"
local library = require "nanostage.library"
local ns = require "nanostage"
local rule = require "nanostage.rule"
local sweep = require "nanostage.sweep"
local trend = require "nanostage.trend"

local M = {}

-- the analysis layer's names study scripts use as study.X
for _, k in ipairs { "paper_order", "motions", "groups", "derived", "is_angle", "si_unit", "unit", "label",
                     "signals", "metrics", "value", "spread", "largest_difference", "decay", "explain" } do
  M[k] = analysis[k]
end

-- ---- the context of a study script ---------------------------------------

-- study.context(id[, stage]) -> ctx = {id, quick, dir, workers, hdf5}: from the
-- `nanostage study` command (M.options), or from the script's arguments when
-- run with `nanostage run SCRIPT [--quick] [-o DIR]`; with a library stage
-- name, also that stage: local ctx, stage = study.context("S1", "htype_reference")
M.options = nil
function M.context(id, stage)
  local o = M.options or {}
  local quick = o.quick
  if quick == nil then
    quick = false
    for _, a in ipairs(rawget(_G, "arg") or {}) do
      if a == "--quick" then quick = true end
    end
  end
  local dir = o.output or ns.options.output or ("out/studies/" .. id)
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  ok, err = core.fs_clean_temps(dir) -- figures and tables a killed run left half-written
  if not ok then error(err, 0) end
  local ctx = { id = id, quick = quick, dir = dir, workers = o.workers, hdf5 = o.hdf5, started = core.proc_clock() }
  if stage then return ctx, ns.stage(stage) end
  return ctx
end

-- study.find(root) -> {{id = "S1", n = 1, file = path}, ...}: the scripts
-- examples/studies/s<N>_*.lua, by N
function M.find(root)
  local dir = (root or library.root()) .. "/examples/studies"
  local out = {}
  for _, f in ipairs(core.fs_list(dir) or {}) do
    local n = f:match "^s(%d+)_.*%.lua$"
    if n then out[#out + 1] = { id = "S" .. n, n = tonumber(n), file = dir .. "/" .. f } end
  end
  table.sort(out, function(a, b) return a.n < b.n end)
  return out
end

-- ---- helpers shared by the study scripts ----------------------------------

-- a value with its display unit: "12.3 nm", "45.6 nrad"
function M.fmt(v, signal)
  if v == nil or v == false then return "—" end
  local s, u = M.unit(signal)
  return ("%.4g %s"):format(v * s, u)
end

-- the sweep options of a study: one case directory under the report (so
-- identical cases of different sweeps run once), a CSV per sweep, workers,
-- and with `study --hdf5` (ctx.hdf5) an HDF5 file per sweep with the series
function M.sweep_opts(ctx, name, extra)
  local o = { dir = ctx.dir .. "/sweeps", csv = name .. ".csv", workers = ctx.workers, name = ctx.id .. " " .. name,
              hdf5 = ctx.hdf5 }
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end

-- parses a paper trend-table cell ("Sca↑ Scw↓ (Δx_Fy↓) St↑") into {group = arrow}
function M.parse_cell(text)
  local out = {}
  text = (text or ""):gsub("%b()", " ")
  for g, a in text:gmatch "(%a+)(\xE2\x86[\x91\x93])" do
    for _, k in ipairs(M.groups) do
      if k == g then out[g] = a end
    end
  end
  return out
end

-- compares a computed trend table with the paper's cells {row name = {signal
-- = "Sca↑ ..."}}: returns rows for a report table and totals {agree,
-- opposite, missed, extra}
function M.compare_trends(t, paper)
  local rows, tot = {}, { agree = 0, opposite = 0, missed = 0, extra = 0, paper = 0 }
  for _, row in ipairs(t.rows) do
    local p = paper[row.name] or {}
    local per = { agree = 0, opposite = 0, missed = 0, extra = 0, paper = 0 }
    for _, s in ipairs(t.signals) do
      local want = M.parse_cell(p[s])
      for _, g in ipairs(t.groups) do
        local got = row.cells[s][g].symbol:gsub("%*", "")
        local w = want[g]
        if w then
          per.paper = per.paper + 1
          if got == w then per.agree = per.agree + 1
          elseif got == "↑" or got == "↓" then per.opposite = per.opposite + 1
          else per.missed = per.missed + 1 end
        elseif got == "↑" or got == "↓" then
          per.extra = per.extra + 1
        end
      end
    end
    for k, v in pairs(per) do tot[k] = tot[k] + v end
    rows[#rows + 1] = { row.name, per.paper, per.agree, per.opposite, per.missed, per.extra }
  end
  return rows, tot
end

-- the trend section of a report: the computed table, the paper's, and their agreement
function M.trend_section(r, t, title, paper_md, paper)
  r:para("Computed from the sweep (threshold %.0f %%; the metric of each phase is its largest |error|; "
    .. "↑*/↓* non-monotone with a net change, ↕ non-monotone without one; empty: no substantial effect):",
    100 * t.threshold)
  r:raw(trend.markdown(t, title))
  r:para "The paper's table, as printed in docs/STUDIES.md:"
  r:raw(paper_md)
  local rows, tot = M.compare_trends(t, paper)
  r:para "Agreement, arrow by arrow (for the signals and phases in both tables):"
  r:table({ "parameter", "paper arrows", "same", "opposite", "no effect here", "arrows only here" }, rows)
  return tot
end

-- writes the report, prints where it is, returns the elapsed seconds
function M.finish(ctx, r)
  local path = r:write(ctx.dir)
  local el = core.proc_clock() - ctx.started
  local counts = {}
  for _, f in ipairs(r.findings) do counts[f.verdict] = (counts[f.verdict] or 0) + 1 end
  local parts = {}
  for _, v in ipairs { "reproduced", "partly", "not reproduced", "not available" } do
    if counts[v] then parts[#parts + 1] = ("%d %s"):format(counts[v], v) end
  end
  local cparts = {}
  if #(r.closed_findings or {}) > 0 then
    local cc, changed = {}, 0
    for _, f in ipairs(r.closed_findings) do
      cc[f.verdict] = (cc[f.verdict] or 0) + 1
      if f.verdict ~= f.open then changed = changed + 1 end
    end
    for _, v in ipairs { "reproduced", "partly", "not reproduced", "not available" } do
      if cc[v] then cparts[#cparts + 1] = ("%d %s"):format(cc[v], v) end
    end
    cparts = { ("; closed loop: %s, %d changed"):format(table.concat(cparts, ", "), changed) }
  end
  print(("%s: %s (%s%s) in %.1f s"):format(ctx.id, path, table.concat(parts, ", "), cparts[1] or "", el))
  return el
end

-- writes text to ctx.dir/name; returns name
function M.write(ctx, name, text)
  local ok, err = core.fs_write_atomic(ctx.dir .. "/" .. name, text)
  if not ok then error(err, 0) end
  return name
end

-- writes the trend CSVs of a study: trend<suffix>.csv (open loop) and, if
-- given, trend<suffix>_closed.csv (suffix e.g. "_stiffness", default "")
function M.write_trends(ctx, open, closed, suffix)
  suffix = suffix or ""
  M.write(ctx, "trend" .. suffix .. ".csv", trend.csv(open))
  if closed then M.write(ctx, "trend" .. suffix .. "_closed.csv", trend.csv(closed)) end
end

-- the cases of a figure: those where keep(c) holds (all when keep is nil),
-- each relabelled to label(c) when label is given (the cases change in place)
function M.pick(cases, keep, label)
  local out = {}
  for _, c in ipairs(cases) do
    if not keep or keep(c) then
      if label then c.label = label(c) end
      out[#out + 1] = c
    end
  end
  return out
end

-- a figure of the report: draw(items, ctx.dir/file, opts) (plot.time_history,
-- plot.bars, ...) added to r under its file name with the caption
function M.figure(ctx, r, draw, items, file, opts, caption)
  r:figure(draw(items, ctx.dir .. "/" .. file, opts):match "[^/]+$", caption)
end

-- the report of a study this build cannot run: o = {setup = why, trend =
-- Markdown for the trend section, finding = {claim, reason} (judged "not
-- available" with that reason), figures = text (default "None.")}; writes it like M.finish
function M.not_available(ctx, r, o)
  r:section "Setup"
  r:para(o.setup)
  r:section "Trend table"
  r:raw(o.trend)
  r:section "Findings"
  r:finding { claim = o.finding.claim, na = o.finding.reason }
  r:section "Figures"
  r:para(o.figures or "None.")
  r:section "Data"
  r:para "None."
  return M.finish(ctx, r)
end

-- a user library directory under the report for generated components
-- (flatness specs, environments of chosen amplitude): writes name.yaml
-- files and adds the directory to the library search path
function M.library(ctx, files)
  local dir = ctx.dir .. "/library"
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then error(err, 0) end
  for name, text in pairs(files) do
    ok, err = core.fs_write_atomic(dir .. "/" .. name .. ".yaml", text)
    if not ok then error(err, 0) end
  end
  ns.add_path(dir)
  return dir
end

-- runs one sweep per row {name, path, values, direction, file} on stage and
-- returns the trend table over all rows, the results by row name, and the
-- trend CSV written to ctx.dir/trend.csv; opts go to every sweep
function M.sweep_rows(ctx, stage, rows, opts)
  local results, trows = {}, {}
  for _, row in ipairs(rows) do
    local o = M.sweep_opts(ctx, row.file or row.path, opts)
    local res = sweep.one(stage, row.path, row.values, o)
    results[row.name] = res
    trows[#trows + 1] = { name = row.name, path = row.path, direction = row.direction or "magnitude decreasing",
                          cases = res.cases, value = row.value }
  end
  local t = trend.table({ cases = trows[1].cases }, trows, { threshold = ctx.threshold })
  M.write(ctx, "trend.csv", trend.csv(t))
  return t, results
end

-- ---- closed-loop variants (docs/STUDIES.md: every study also runs closed loop) --

-- the stages the paper's studies run on (docs/STUDIES.md, "Two instances"):
-- the symmetric reference and the paper-faithful stage; csv: the prefix of an
-- instance's CSVs and figures (nil: none, the reference); servo: the library
-- servo of its closed-loop variants (each tuned to its own stage's modes,
-- docs/SERVO.md §4); closed = false would leave its closed-loop variants out,
-- closed_why saying why
M.INSTANCES = {
  { stage = "htype_reference", what = "the designer's symmetric reference", servo = "servo_150hz" },
  { stage = "htype_paper", csv = "paper_", what = "the paper-faithful stage", servo = "servo_paper" },
}

-- the instance as a study's quick mode runs it where the study keeps the tests'
-- time (S2, S3): the second stage's closed loop left out (closed = false, with
-- why), in the full study the instance itself
function M.quick_open(ctx, inst)
  if not (ctx.quick and inst.csv) then return inst end
  local c = {}
  for k, v in pairs(inst) do c[k] = v end
  c.closed, c.closed_why = false, "not run closed loop in quick mode (the full study runs it with `" .. inst.servo
    .. "`): quick mode is what the tests run, and keeps their time."
  return c
end

-- the settings that switch an instance's stage to its closed-loop variant:
-- the base on its isolators and the instance's servo (docs/SERVO.md §10)
function M.closed_set(inst)
  return { { "base.mount", "isolated" }, { "servo", inst.servo } }
end

-- the crossover of an instance's servo on axis ("x", "y", "thz") as the library
-- entry gives it ("50 Hz"): the axis's own bandwidth, else the servo's
function M.servo_bw(inst, axis)
  local sv = library.get("servo", inst.servo)
  local ax = sv.axes and sv.axes[axis]
  return (ax and ax.bandwidth) or sv.bandwidth
end

-- "`servo_150hz` on `htype_reference`, `servo_paper` on `htype_paper`" for a setup paragraph
function M.servos_text()
  local parts = {}
  for _, inst in ipairs(M.INSTANCES) do parts[#parts + 1] = ("`%s` on `%s`"):format(inst.servo, inst.stage) end
  return table.concat(parts, ", ") .. " (each tuned to its stage's modes, docs/SERVO.md §4)"
end

-- a tally line of a study's summary: counts of verdicts {reproduced = n, ...}
-- of findings fs (each with .result or judged by nanostage.rule) as "R / P / N"
function M.tally(fs)
  local rule = require "nanostage.rule"
  local n = { reproduced = 0, partly = 0, ["not reproduced"] = 0, ["not available"] = 0 }
  for _, f in ipairs(fs) do
    local v = f.result or rule.verdict(f)
    n[v] = n[v] + 1
  end
  return ("%d / %d / %d%s"):format(n.reproduced, n.partly, n["not reproduced"],
    n["not available"] > 0 and (" (+%d n/a)"):format(n["not available"]) or "")
end

-- study.instance_groups(inst, groups) -> the study.batch groups of one
-- instance: copies of groups with each csv (and opts.csv, when given)
-- under the instance's prefix inst.csv, the closed-loop groups (set =
-- M.CLOSED, or closed = true with settings of their own in set, applied after
-- the closed loop's) set to the instance's closed loop (M.closed_set), or
-- left out where inst.closed == false; returns groups, opts
function M.instance_groups(inst, groups, opts)
  local out = {}
  for _, g in ipairs(groups) do
    if not (inst.closed == false and (g.set == M.CLOSED or g.closed)) then
      local c = {}
      for k, v in pairs(g) do c[k] = v end
      if c.csv and inst.csv then c.csv = inst.csv .. c.csv end
      if c.set == M.CLOSED then c.set = M.closed_set(inst) end
      if c.closed then -- (a closed-loop group with settings of its own: the instance's closed loop first)
        local set = M.closed_set(inst)
        for _, kv in ipairs(c.set or {}) do set[#set + 1] = kv end
        c.set, c.closed = set, nil
      end
      out[#out + 1] = c
    end
  end
  local o = {}
  for k, v in pairs(opts or {}) do o[k] = v end
  if o.csv and inst.csv then o.csv = inst.csv .. o.csv end
  return out, o
end

-- the file name of an instance's output: "trend.csv" -> "trend_paper.csv"
-- for htype_paper (suffix before the extension), unchanged for the reference
function M.instance_file(inst, name)
  if not inst.csv then return name end
  local base, ext = name:match "^(.-)(%.[^.]+)$"
  return (base or name) .. "_" .. inst.csv:gsub("_$", "") .. (ext or "")
end

-- the paragraph of an instance's closed-loop subsection when its closed loop is not run
function M.closed_not_run(r, inst)
  r:para("`%s`: %s", inst.stage, inst.closed_why)
end

-- the trend section of a study on the instances: for each run = {inst, t,
-- tc} a subsection "`stage`" with the open-loop table beside the paper's
-- (M.trend_section; o.open(run) instead, where given) and one "`stage`, closed
-- loop" with the closed-loop table (M.closed_trend_section, o.note: its
-- setup, a text or function(run) -> text, default the instance's servo; sets
-- run.cdiff) or why it is not run (M.closed_not_run)
function M.instance_trends(r, runs, title, paper_md, paper, o)
  o = o or {}
  for _, run in ipairs(runs) do
    r:subsection(("`%s`"):format(run.inst.stage))
    if o.open then o.open(run) else M.trend_section(r, run.t, title, paper_md, paper) end
    r:subsection(("`%s`, closed loop"):format(run.inst.stage))
    if run.tc then
      local note = type(o.note) == "function" and o.note(run) or o.note
        or ("base on its isolators, `%s` on the interferometer-measured x, y and θz"):format(run.inst.servo)
      run.cdiff = select(2, M.closed_trend_section(r, run.t, run.tc, title, paper, note))
    else
      M.closed_not_run(r, run.inst)
    end
  end
end

-- "`htype_reference` (the designer's symmetric reference) and ..." for a setup paragraph
function M.instances_text()
  local parts = {}
  for _, inst in ipairs(M.INSTANCES) do parts[#parts + 1] = ("`%s` (%s)"):format(inst.stage, inst.what) end
  return table.concat(parts, " and ")
end

-- the summary section's table of a two-instance study: for each run = {inst,
-- open_f, closed_f, tot, ctot} (findings with .result; tot, ctot: the paper
-- table's agreement totals open and closed loop, study.compare_trends, or nil;
-- no_closed: the closed-loop cells' text when closed_f is nil, default "not run")
-- the verdict counts and the arrows; tables names the paper's table(s), nil
-- for a study without one
function M.summary(r, runs, tables)
  local rows = {}
  for _, run in ipairs(runs) do
    local function arrows(t)
      return t and ("%d / %d / %d of %d"):format(t.agree, t.opposite, t.missed, t.paper) or "—"
    end
    local none = run.no_closed or "not run"
    rows[#rows + 1] = { "`" .. run.inst.stage .. "`", #run.open_f, M.tally(run.open_f),
      run.closed_f and M.tally(run.closed_f) or none, tables and arrows(run.tot) or "—",
      tables and (run.closed_f and arrows(run.ctot) or none) or "—" }
  end
  r:para("The paper's findings judged by their rules on each stage (R / P / N: reproduced / partly / not reproduced)%s:",
    tables and (", and the paper's %s arrows: same / opposite / no effect here"):format(tables) or " (the paper prints no trend table for this study)")
  local t = tables or "table"
  r:table({ "stage", "findings", "open loop R / P / N", "closed loop R / P / N", t .. " open: same / opp. / none",
    t .. " closed: same / opp. / none" }, rows)
end

-- the sum of agreement totals (study.compare_trends) of a study's tables, nil when none is given
function M.add_totals(...)
  local out
  for _, t in ipairs { ... } do
    out = out or { agree = 0, opposite = 0, missed = 0, extra = 0, paper = 0 }
    for k in pairs(out) do out[k] = out[k] + (t[k] or 0) end
  end
  return out
end

-- the closed-loop marker of a study.batch group (set = M.CLOSED): the base on
-- its isolators and the reference's servo; study.instance_groups (or
-- add_loops' o.inst) replaces it by the instance's own closed loop (M.closed_set)
M.CLOSED = M.closed_set(M.INSTANCES[1])

-- appends to a study.batch group list the open-loop sweep of row = {name,
-- path, values} and its closed-loop variant over cvalues (M.CLOSED), CSVs
-- sweeps/<path>.csv and sweeps/closed_<path>.csv. o: prefix (of the open
-- group's name, default ""), closed_prefix (default "closed "), cost (open),
-- closed_cost (default 1.7: the servo and the isolators cost more), csv (a
-- prefix of both CSV names, e.g. an instance's "paper_"), inst (the closed
-- loop of that instance, M.closed_set; default the marker M.CLOSED)
function M.add_loops(groups, row, cvalues, o)
  o = o or {}
  local pre = o.csv or ""
  groups[#groups + 1] = { name = (o.prefix or "") .. row.name, path = row.path, values = row.values, cost = o.cost,
    csv = pre .. row.path .. ".csv" }
  groups[#groups + 1] = { name = (o.closed_prefix or "closed ") .. row.name, path = row.path, values = cvalues,
    set = o.inst and M.closed_set(o.inst) or M.CLOSED, cost = o.closed_cost or 1.7, suffix = ", closed loop", csv = pre .. "closed_" .. row.path .. ".csv" }
  return groups
end

-- the trend table of rows = {{name, path, direction (default "magnitude
-- decreasing"), value}, ...} over the batch results all[prefix .. name];
-- returns the table and the results by row name. opts go to trend.table.
function M.trend_of(all, prefix, rows, opts)
  local res, trows = {}, {}
  for _, row in ipairs(rows) do
    res[row.name] = all[prefix .. row.name]
    trows[#trows + 1] = { name = row.name, path = row.path, direction = row.direction or "magnitude decreasing",
                          cases = res[row.name].cases, value = row.value }
  end
  return trend.table({ cases = trows[1].cases }, trows, opts), res
end

-- the closed-loop lines of a study's findings: closed_f[i] (judged by its
-- rule) beside open_f[i]'s verdict; its reason is the first sentence of its
-- own (the numbers) and why[i](f, o) (what the loop changes), or the whole
-- reason where why[i] is nil. f and o carry their verdicts as f.result, o.result.
function M.closed_findings(r, open_f, closed_f, why)
  for i, f in ipairs(closed_f) do
    local w, o = why[i], open_f[i]
    f.result, o.result = rule.verdict(f), o.result or rule.verdict(o)
    local spec = {}
    for k, v in pairs(f) do spec[k] = v end
    spec.result, spec.open = nil, o.result
    spec.reason = w and (M.first_sentence(f.reason) .. " " .. w(f, o)) or f.reason
    r:closed_finding(spec)
  end
end

local function show(v)
  if type(v) == "number" then return ("%.6g"):format(v) end
  return tostring(v)
end

-- study.batch(ctx, stage, groups, opts) -> results by group name, each
-- {cases = {...}} in the group's order (as sweep.one / sweep.compare return).
-- Every case of every group runs in one sweep, the costliest first, so both
-- workers stay busy to the end; identical cases of different groups run once.
-- A group is {name, path, values, set, cost, csv} (one parameter over values)
-- or {name, variants = {{label, {path = value}}, ...}, set, cost, csv}; set =
-- {{path, value}, ...} applied before the group's own value (e.g. M.CLOSED);
-- cost: a relative cost hint (default 1), or function(value, case) -> hint; csv: the group's CSV in sweeps/;
-- suffix: appended to the group's case labels (e.g. ", closed loop").
-- opts go to the sweep (series, extract, ...), opts.csv names the combined CSV;
-- opts.tolerate: a case that fails (touch-down, divergence) is left out and
-- listed in its group's failed = {{label, message, error}} (error: the
-- nanostage.errors object) instead of raising.
function M.batch(ctx, stage, groups, opts)
  opts = opts or {}
  local cases, owner = {}, {}
  for gi, g in ipairs(groups) do
    local list = {}
    local pre = g.set or {}
    if g.variants then
      for _, v in ipairs(g.variants) do
        local set, paths = { table.unpack(pre) }, {}
        for p in pairs(v[2] or {}) do paths[#paths + 1] = p end
        table.sort(paths)
        for _, p in ipairs(paths) do set[#set + 1] = { p, v[2][p] } end
        list[#list + 1] = { label = v[1] .. (g.suffix or ""), set = set, values = { variant = v[1] } }
      end
    else
      for _, v in ipairs(g.values) do
        local set = { table.unpack(pre) }
        set[#set + 1] = { g.path, v }
        list[#list + 1] = { label = g.path .. " = " .. show(v) .. (g.suffix or ""), set = set, values = { [g.path] = v } }
      end
    end
    for _, c in ipairs(list) do
      local v = c.set[#c.set] and c.set[#c.set][2]
      c.cost = type(g.cost) == "function" and g.cost(v, c) or g.cost or 1
      cases[#cases + 1], owner[#cases + 1] = c, gi
    end
  end
  local idx = {}
  for i = 1, #cases do idx[i] = i end
  table.sort(idx, function(a, b)
    if cases[a].cost ~= cases[b].cost then return cases[a].cost > cases[b].cost end
    return a < b
  end)
  local ordered = {}
  for k, i in ipairs(idx) do ordered[k] = cases[i] end
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  local sopts = M.sweep_opts(ctx, o.csv and o.csv:gsub("%.csv$", "") or "all", o)
  local res = sweep.run(stage, ordered, sopts)
  -- cases that fail (a touch-down, a divergence) are results too with opts.tolerate
  local failed, lost = {}, {}
  for _, f in ipairs(res.failed) do
    lost[f.index] = true
    failed[#failed + 1] = { label = f.label, message = f.message:match "^[^\n]*", error = f.error,
                            group = groups[owner[idx[f.index]]].name }
  end
  local by, k = {}, 0
  for j, i in ipairs(idx) do
    if not lost[j] then k = k + 1 by[i] = res.cases[k] end
  end
  local out = {}
  for _, g in ipairs(groups) do out[g.name] = { cases = {}, dir = res.dir, failed = {} } end
  for _, f in ipairs(failed) do table.insert(out[f.group].failed, f) end
  for i = 1, #cases do
    local c = by[i]
    if c then table.insert(out[groups[owner[i]].name].cases, c) end
  end
  for _, g in ipairs(groups) do
    if g.csv then
      out[g.name].csv = sweep.write_csv(out[g.name], ctx.dir .. "/sweeps/" .. g.csv)
    end
  end
  return out, res
end

-- the first sentence of a finding's reason (its numbers), for the closed-loop line
function M.first_sentence(text)
  local i = (text or ""):find("%. %u")
  return i and text:sub(1, i) or (text or "")
end

-- the closed-loop part of a trend section: the closed-loop table (same rows,
-- servo on, base isolated), its agreement with the paper's table, and the
-- cells that change from open loop. Returns the totals against the paper and
-- {same, changed, list} against open loop.
function M.closed_trend_section(r, t_open, t_closed, title, paper, note)
  r:para("Closed loop (%s), computed the same way:", note or "base on its isolators, the stage's servo on the "
    .. "interferometer-measured x, y and θz")
  r:raw(trend.markdown(t_closed, title))
  local tot
  if paper then
    local rows
    rows, tot = M.compare_trends(t_closed, paper)
    r:para "Agreement of the closed-loop table with the paper's, arrow by arrow:"
    r:table({ "parameter", "paper arrows", "same", "opposite", "no effect here", "arrows only here" }, rows)
  end
  local crow, all = {}, { same = 0, changed = 0 }
  for i, row in ipairs(t_closed.rows) do
    local orow = t_open.rows[i]
    local same, ch, list = 0, 0, {}
    for _, s in ipairs(t_closed.signals) do
      for _, g in ipairs(t_closed.groups) do
        local a = orow and orow.cells[s] and orow.cells[s][g] and orow.cells[s][g].symbol or "—"
        local b = row.cells[s][g].symbol
        if a ~= "—" or b ~= "—" then
          if a == b then same = same + 1
          else
            ch = ch + 1
            list[#list + 1] = ("%s %s %s→%s"):format(M.label(s), g, a == "—" and "·" or a, b == "—" and "·" or b)
          end
        end
      end
    end
    all.same, all.changed = all.same + same, all.changed + ch
    crow[#crow + 1] = { row.name, same, ch, #list > 0 and table.concat(list, ", ") or "none" }
  end
  r:para "Open loop against closed loop, cell by cell (· = no substantial effect):"
  r:table({ "parameter", "same symbol", "changed", "changes (open→closed)" }, crow)
  return tot, all
end

-- a rule check (nanostage.rule) on the largest spread (study.spread) of a
-- metric over signals: {what, value, op, ref, fmt = "pct", at = the signal (nil when nothing changes),
-- from = how to recompute it from the sweep's CSV sweeps/<csv>}
function M.spread_check(what, cases, signals, group, op, ref, csv, stat)
  local w, at = 0, nil
  for _, sg in ipairs(signals) do
    local x = M.spread(cases, sg, group, stat)
    if x > w then w, at = x, sg end
  end
  return { what, w, op, ref, fmt = "pct", at = at and M.label(at),
           from = csv and { "spread", "sweeps/" .. csv, signals, group, stat or "maxabs" } or nil }
end

-- study.samples(run, signals, every) -> {t = {...}, phases = {...}, [signal] =
-- {...}}: every `every`-th sample of the run (plain decimation, not an
-- envelope), so that two runs on the same trajectory can be subtracted sample
-- by sample (plot.difference); for the model comparisons' extract
function M.samples(run, signals, every)
  every = every or 4
  local t = run:column "t"
  local out = { t = {}, phases = sweep.phase_intervals(t, run:column "phase") }
  for i = 1, #t, every do out.t[#out.t + 1] = t[i] end
  for _, name in ipairs(signals) do
    local x, y = run:column(name), {}
    for i = 1, #x, every do y[#y + 1] = x[i] end
    out[name] = y
  end
  return out
end

-- the time window of a settle-window zoom: from 20 ms before the first settle
-- phase of a case's series to its end
function M.settle_xlim(case)
  for _, p in ipairs(case.series and case.series.phases or {}) do
    if p[1] == "settle" then return { p[2] - 0.02, p[3] } end
  end
end

-- the case of a result whose parameter value (SI) is v
function M.case_at(result, path, v)
  for _, c in ipairs(result.cases) do
    if c.si and c.si[path] and math.abs(c.si[path] - v) < 1e-12 then return c end
  end
end

return M
