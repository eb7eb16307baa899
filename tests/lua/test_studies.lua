-- Every bundled study in its quick mode (`nanostage study S<N> --quick`):
-- it runs from one command and its report has every section, a verdict for
-- each finding that follows from the finding's own numbers by its rule
-- (findings.json, rechecked here, the CSV-sourced numbers recomputed from the
-- sweeps), and the figures and data it names. Also the paper-cell parser.
local core = require "nanostage.core"
local study = require "nanostage.study"
local check = require "check"

local c = study.parse_cell "SB↓ Scw↓ Sca↓ (Sca minimal near Δx_bsv ≈ 10 mm)"
check.ok(c.SB == "↓" and c.Scw == "↓" and c.Sca == "↓" and c.St == nil, "paper cell parsed")
c = study.parse_cell "(Δx_Fy↓) St↑"
check.ok(c.St == "↑" and next(c, next(c)) == nil, "a parenthesised condition is not a phase")

-- verdict rules (nanostage.rule): all checks hold → reproduced; the partly checks → partly; else not
local rule = require "nanostage.rule"
local report = require "nanostage.report"
local yes, no = { "a", 0.2, ">=", 0.1 }, { "b", 0.05, ">=", 0.1 }
check.eq(rule.verdict { checks = { yes } }, "reproduced", "one check holds")
check.eq(rule.verdict { checks = { no } }, "not reproduced", "one check fails")
check.eq(rule.verdict { checks = { yes, no } }, "partly", "two checks, one holds: partly by default")
check.eq(rule.verdict { checks = { yes, no }, partly = { no } }, "not reproduced", "the stated partly check fails")
check.eq(rule.verdict { checks = { yes, no }, partly = {} }, "not reproduced", "no partly")
check.eq(rule.verdict { checks = { { "c", nil, "<", 1 } } }, "not reproduced", "a missing number fails its check")
check.eq(rule.verdict { checks = { { "d", "B", "==", "A" } } }, "not reproduced", "names compared")
check.eq(rule.verdict { na = "no data" }, "not available", "not available")
check.raises({ "verdict is its rule's output" }, report.new("t").finding, report.new("t"),
  { claim = "x", verdict = "reproduced", checks = { yes } })
check.raises({ "needs checks" }, rule.verdict, { claim = "x" })

-- the envelope decay rate of a decaying 200 Hz sine in a working phase (reference: σ = 4/s exactly)
do
  local t, ph, x = {}, {}, {}
  for i = 1, 4001 do
    t[i] = (i - 1) / 1e4
    ph[i] = (t[i] >= 0.05 and t[i] < 0.35) and "scan_work" or "rest"
    x[i] = 3e-8 + 2e-8 * math.exp(-4 * t[i]) * math.sin(2 * math.pi * 200 * t[i])
  end
  local run = { column = function(_, name) return ({ t = t, phase = ph, e_x = x })[name] end }
  check.near(study.decay(run, { "e_x" }).e_x, 4, 0.2, "decay rate of e^(−4t) sin(2π·200 t)")
end

-- the servo of each instance (docs/SERVO.md §4.1): servo_paper is the crossover rule's output on htype_paper's
-- isolated plants, and its SISO margins meet the acceptance; servo_150hz's do not there (it touches down)
do
  local loop = require "nanostage.study_loop"
  local library = require "nanostage.library"
  local ns = require "nanostage"
  local core = require "nanostage.core"
  local function hz(v) return type(v) == "number" and v or assert(core.units_to_si(v, "Hz")) end
  check.eq(study.INSTANCES[2].servo, "servo_paper", "htype_paper's closed loop runs servo_paper")
  local rule_out = loop.rule("htype_paper", { mount = "isolated" })
  local yaml = library.get("servo", "servo_paper")
  for _, a in ipairs(loop.AXES) do
    local ax = yaml.axes[a]
    check.near(hz(ax.bandwidth), rule_out[a].bandwidth, 1e-9, "servo_paper " .. a .. ": the rule's crossover")
    check.near(hz(ax.notches[1].frequency), rule_out[a].notch.frequency, 1e-9, "servo_paper " .. a .. ": the rule's notch")
  end
  for _, mount in ipairs { "isolated", "clamped" } do
    local m = loop.margins("htype_paper", "servo_paper", { mount = mount })
    for _, a in ipairs(loop.AXES) do
      check.ok(m[a].ok, ("servo_paper on htype_paper (%s), %s: PM %.1f deg >= 30, GM %.1f dB >= 6"):format(mount, a,
        m[a].pm_deg, m[a].gm_db))
    end
  end
  -- bad input: named, with what was expected
  check.raises({ "study_loop.rule", "mount", "clamped" }, loop.rule, "htype_paper", { mount = "floating" })
  check.raises({ "study_loop.controller", "'w'", "> 0" }, loop.controller, { kp = 1, ki = 1, kd = 1, tau = 1 }, 0)
  check.raises({ "study_loop.resonances", "3 plant values for 2 frequencies" }, loop.resonances,
    { { 1, 0 }, { 1, 0 }, { 1, 0 } }, { 10, 20 }, 1)
  check.raises({ "study_loop.margins", "'servo'" }, loop.margins, "htype_paper", 42)
  local bad = loop.margins("htype_paper", "servo_150hz", { mount = "isolated" })
  check.ok(not bad.x.ok and bad.x.gm_db < 0, ("servo_150hz on htype_paper: x GM %.1f dB < 0"):format(bad.x.gm_db))
  -- the loop of a rigid body: |C N P|(jω_c) = 1 and the phase margin is the design's (the gain rule, §3)
  local s = ns.stage "htype_paper"
  s:set("servo", "servo_paper")
  for _, a in ipairs(loop.AXES) do
    local ax = s:compile():servo().axes[a]
    local w = 2 * math.pi * ax.bandwidth
    local c = loop.controller(ax, w)
    local l = { -c[1] / (ax.plant * w * w), -c[2] / (ax.plant * w * w) }
    check.near(math.sqrt(l[1] ^ 2 + l[2] ^ 2), 1, 1e-9, a .. ": |L(jω_c)| of the rigid plant")
    check.near(180 + math.deg(math.atan(l[2], l[1])), math.deg(ax.phase_margin), 1e-6, a .. ": phase margin of the rigid plant")
  end
end

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_studies: NANOSTAGE_EXE not set; skipped"
  return
end
local all = {}
for _, s in ipairs(study.find()) do
  if s.n <= 5 then all[#all + 1] = s end
end
check.ok(#all == 6 and all[1].id == "S0" and all[6].id == "S5", "the paper's studies S0-S5 found")
-- a study's findings.json: every verdict follows from its own numbers by its rule, and every number a
-- check says it took from a sweep CSV is that CSV's number (an implementation independent of nanostage.rule)
local json = require "nanostage.json"
local null = require("cjson.safe").null
local function num(v) return v == "inf" and math.huge or (v == "-inf" and -math.huge or v) end
local CMP = { ["<"] = function(a, b) return a < b end, ["<="] = function(a, b) return a <= b end,
  [">"] = function(a, b) return a > b end, [">="] = function(a, b) return a >= b end,
  ["=="] = function(a, b) return a == b end, ["~="] = function(a, b) return a ~= b end }
local function holds(c)
  local v, ref = num(c.value), num(c.threshold)
  if v == nil or v == null or (type(v) == "number" and v ~= v) then return false end
  return CMP[c.op](v, ref)
end
-- sweeps/<name>.csv: case, the parameter columns (a quantity's SI number and
-- its unit, or a variant's name), signal, group, stat, value, unit: the
-- columns by the header's names
local function csv_values(path)
  local f = assert(io.open(path), path)
  local out = {}
  local col = {}
  local k = 0
  for name in (f:read "l" .. ","):gmatch "([^,]*)," do
    k = k + 1
    col[name] = col[name] or k
  end
  for line in f:lines() do
    local fields, i = {}, 1
    while i <= #line do
      if line:sub(i, i) == '"' then
        local j = line:find('"', i + 1, true)
        fields[#fields + 1], i = line:sub(i + 1, j - 1), j + 2
      else
        local j = line:find(",", i, true) or (#line + 1)
        fields[#fields + 1], i = line:sub(i, j - 1), j + 1
      end
    end
    local case, sg, g, st, v = fields[1], fields[col.signal], fields[col.group], fields[col.stat], tonumber(fields[col.value])
    out[case] = out[case] or {}
    out[case][sg .. "|" .. g .. "|" .. st] = v
  end
  f:close()
  return out
end
local function recompute(dir, from)
  local cases = csv_values(dir .. "/" .. from[2])
  if from[1] == "spread" then
    local best = 0
    for _, sg in ipairs(from[3]) do
      local lo, hi = math.huge, -math.huge
      for _, vals in pairs(cases) do
        local v = vals[sg .. "|" .. from[4] .. "|" .. from[5]]
        if v then lo, hi = math.min(lo, v), math.max(hi, v) end
      end
      if hi > 1e-11 then best = math.max(best, (hi - lo) / hi) end
    end
    return best
  end
  if from[1] == "rise" then
    local best = 0
    for _, sg in ipairs(from[5]) do
      local key = sg .. "|" .. from[6] .. "|" .. from[7]
      local a, b = cases[from[3]] and cases[from[3]][key], cases[from[4]] and cases[from[4]][key]
      if a and b and b - a > 1e-11 then best = math.max(best, b - a) end
    end
    return best
  end
  return cases[from[3]] and cases[from[3]][from[4] .. "|" .. from[5] .. "|" .. from[6]]
end
-- the stage subsections of a report's Findings section: {{name, open = text of "### `name`", closed = text
-- of "### `name`, closed loop"}, ...} in order (none for a one-stage report)
local function instance_subsections(sec)
  local out, by, starts = {}, {}, {}
  local text = "\n" .. sec
  for at in text:gmatch "()\n### " do starts[#starts + 1] = at end
  starts[#starts + 1] = #text + 1
  for i = 1, #starts - 1 do
    local chunk = text:sub(starts[i] + 5, starts[i + 1] - 1)
    local head, body = chunk:match "^([^\n]*)\n?(.*)$"
    local name, rest = head:match "^`([^`]+)`(.*)$"
    if name then
      if not by[name] then by[name] = { name = name }; out[#out + 1] = by[name] end
      by[name][rest == ", closed loop" and "closed" or "open"] = body
    end
  end
  return out
end
-- the number of verdict lines in a report text (closed: the closed-loop ones)
local function count_verdicts(text, closed)
  local n = 0
  for _ in ("\n" .. (text or "")):gmatch(closed and "\n%- closed loop: %*%*[^*]+%*%* %(" or "\n%- %*%*") do n = n + 1 end
  return n
end
-- the verdicts printed in a report, in order: open-loop lines, closed-loop lines
local function printed_verdicts(text)
  local open, closed = {}, {}
  for line in text:gmatch "[^\n]+" do
    local v = line:match "^%- closed loop: %*%*([^*]+)%*%*"
    if v then closed[#closed + 1] = v else
      v = line:match "^%- %*%*([^*]+)%*%*"
      if v then open[#open + 1] = v end
    end
  end
  return open, closed
end

local nfrom_paper = 0 -- the numbers recomputed from htype_paper's CSVs (sweeps/paper_*.csv)
local LABEL = { reproduced = "reproduced", partly = "partly reproduced", ["not reproduced"] = "not reproduced",
  ["not available"] = "not available" }
local function check_findings(id, dir, text)
  local f = io.open(dir .. "/findings.json")
  check.ok(f, id .. ": findings.json written")
  local doc = json.decode(f:read "a")
  f:close()
  local n, nfrom, nrule = 0, 0, 0
  local popen, pclosed = printed_verdicts(text)
  local kopen, kclosed = 0, 0
  for _, fd in ipairs(doc.findings) do
    n = n + 1
    local want
    if fd.na and fd.na ~= null then
      want = "not available"
    else
      local all, any = true, false
      for _, c in ipairs(fd.checks) do
        local h = holds(c)
        check.eq(c.holds, h, ("%s: check '%s' (%s %s %s)"):format(id, c.what, tostring(c.value), c.op, tostring(c.threshold)))
        all, any = all and h, any or h
        if c.from and c.from ~= null then
          local v = recompute(dir, c.from)
          check.near(v, num(c.value), 1e-9 * math.max(1, math.abs(num(c.value))), id .. ": " .. c.what .. " from " .. c.from[2])
          nfrom = nfrom + 1
          if c.from[2]:find("/paper_", 1, true) then nfrom_paper = nfrom_paper + 1 end
        end
      end
      local partly = false
      if fd.partly and fd.partly ~= null and #fd.partly > 0 then
        partly = true
        for _, c in ipairs(fd.partly) do partly = partly and holds(c) end
      elseif fd.partly_default and fd.partly_default ~= null then
        partly = any
      end
      want = all and "reproduced" or (partly and "partly" or "not reproduced")
    end
    check.eq(fd.verdict, want, ("%s: the verdict of “%s” (%s loop) follows from its checks"):format(id,
      tostring(fd.quote ~= null and fd.quote or fd.claim), fd.loop))
    -- the report prints the verdict beside the paper's sentence, then the rule and its numbers
    local lead = fd.paper ~= null and fd.paper and ("paper %s: “%s”"):format(fd.paper, fd.quote) or ("beyond the paper: " .. fd.claim)
    local found = false
    for line in text:gmatch "[^\n]+" do
      if line:find(lead, 1, true) then
        local v = line:match(fd.loop == "closed" and "^%- closed loop: %*%*([^*]+)%*%*" or "^%- %*%*([^*]+)%*%*")
        if v == LABEL[want] then found = true end
      end
    end
    check.ok(found, ("%s: the %s-loop verdict '%s' printed beside %s"):format(id, fd.loop, LABEL[want], lead))
    -- and at its own place: the k-th finding of its loop in findings.json is the k-th verdict line of that loop
    local k
    if fd.loop == "closed" then kclosed = kclosed + 1; k = pclosed[kclosed] else kopen = kopen + 1; k = popen[kopen] end
    check.eq(k, LABEL[want], ("%s: the %s-loop verdict no. %d in the report"):format(id, fd.loop, fd.loop == "closed"
      and kclosed or kopen))
    if want ~= "not available" then nrule = nrule + 1 end
  end
  local printed = 0
  for _ in text:gmatch "\n  Rule: reproduced if " do printed = printed + 1 end
  check.ok(printed == nrule, ("%s: the rule printed for each of the %d judged findings (%d)"):format(id, nrule, printed))
  check.ok(n > 0, id .. ": findings judged")
  return n, nfrom
end

local base = check.tmpdir "studies"
local nfrom_all = 0
for _, s in ipairs(all) do
  local dir = base .. "/" .. s.id
  local p = io.popen(("NANOSTAGE_NO_TRACEBACK=1 %q study %s --quick -o %q 2>&1; echo rc=$?"):format(exe, s.id, dir))
  local out = p:read "a"
  p:close()
  check.ok(out:find("rc=0", 1, true), s.id .. " ran: " .. out)
  local f = io.open(dir .. "/report.md")
  check.ok(f, s.id .. ": report.md written")
  local text = f:read "a"
  f:close()
  for _, sec in ipairs { "## Setup", "## Trend table", "## Findings", "## Figures", "## Data" } do
    check.ok(text:find("\n" .. sec .. "\n", 1, true), s.id .. " has " .. sec)
  end
  check.ok(text:find("- **", 1, true), s.id .. ": at least one finding with a verdict")
  local _, nf = check_findings(s.id, dir, text)
  -- a study on both stages: its summary counts each stage's verdicts as printed in that stage's subsections
  local subs = instance_subsections(text:match "\n## Findings\n(.-)\n## Figures\n" or "")
  for _, sub in ipairs(subs) do
    local function tally(t, closed)
      local n = { ["reproduced"] = 0, ["partly reproduced"] = 0, ["not reproduced"] = 0, ["not available"] = 0 }
      for v in ("\n" .. (t or "")):gmatch(closed and "\n%- closed loop: %*%*([^*]+)%*%*" or "\n%- %*%*([^*]+)%*%*") do
        if n[v] then n[v] = n[v] + 1 end
      end
      return ("%d / %d / %d%s"):format(n["reproduced"], n["partly reproduced"], n["not reproduced"],
        n["not available"] > 0 and (" (+%d n/a)"):format(n["not available"]) or "")
    end
    local row = text:match("\n| `" .. sub.name:gsub("%p", "%%%0") .. "` | [^\n]+")
    check.ok(row, ("%s: a summary row for %s"):format(s.id, sub.name))
    local cells = {}
    for c in row:gmatch "|([^|]*)" do cells[#cells + 1] = c:match "^%s*(.-)%s*$" end
    check.eq(cells[3], tally(sub.open), ("%s %s: open-loop tally in the summary"):format(s.id, sub.name))
    -- (a stage without closed-loop verdicts of the paper's findings, S5's reference schemes: "—")
    check.eq(cells[4], sub.closed == nil and "—" or (sub.closed:find("not run closed loop", 1, true) and "not run"
      or tally(sub.closed, true)), ("%s %s: closed-loop tally in the summary"):format(s.id, sub.name))
  end
  -- every study of the paper but S0 (the bearing models alone, no stage) runs on both instances
  if s.n >= 1 then
    check.ok(#subs == 2 and subs[1].name == "htype_reference" and subs[2].name == "htype_paper",
      s.id .. " runs on htype_reference and htype_paper")
  end
  nfrom_all = nfrom_all + nf
  -- S1-S4: the closed-loop variant beside the open-loop one: its trend table in the trend section,
  -- a closed-loop line for every finding, a closed-loop figure
  if s.n >= 1 and s.n <= 4 then
    local trend_sec = text:match "\n## Trend table\n(.-)\n## Findings\n"
    local find_sec = text:match "\n## Findings\n(.-)\n## Figures\n"
    check.ok(trend_sec and trend_sec:find("\n### .-[Cc]losed loop\n") and trend_sec:find("Closed loop (", 1, true)
      and trend_sec:find("Open loop against closed loop", 1, true), s.id .. ": closed-loop trend table beside the open-loop one")
    check.ok(find_sec and find_sec:find("\n### [^\n]-[Cc]losed loop\n"), s.id .. ": closed-loop findings")
    -- per stage (a subsection "`stage`" and "`stage`, closed loop"; or one "Closed loop" subsection): a
    -- closed-loop line for each open-loop finding, or the reason the closed loop was not run
    local subs = instance_subsections(find_sec or "")
    if #subs == 0 then subs = { { name = "", open = find_sec or "", closed = find_sec or "" } } end
    for _, sub in ipairs(subs) do
      local nopen, nclosed = count_verdicts(sub.open), count_verdicts(sub.closed, true)
      local skipped = (sub.closed or ""):find("not run closed loop", 1, true)
      check.ok(nopen > 0 and (nclosed == nopen or (skipped and nclosed == 0)),
        ("%s %s: a closed-loop line for each of the %d findings (%d)"):format(s.id, sub.name, nopen, nclosed))
    end
    check.ok(text:find("_closed.png", 1, true), s.id .. ": a closed-loop figure")
    check.ok(out:find("closed loop:", 1, true), s.id .. ": the closed-loop verdicts printed: " .. out)
  end
  -- S4: the main variant is closed loop on the isolators, on both stages, judged from its own CSVs
  if s.id == "S4" then
    check.ok(text:find("S4's main variant is the closed loop on the isolators", 1, true), "S4: the main variant named")
    local f = io.open(dir .. "/findings.json")
    local doc = json.decode(f:read "a")
    f:close()
    local from = {}
    for _, fd in ipairs(doc.findings) do
      for _, c in ipairs(fd.loop == "closed" and fd.checks ~= null and fd.checks or {}) do
        if c.from and c.from ~= null then from[c.from[2]] = (from[c.from[2]] or 0) + 1 end
      end
    end
    for _, inst in ipairs(study.INSTANCES) do
      local csv = "sweeps/" .. (inst.csv or "") .. "closed_nonlinear.csv"
      check.ok((from[csv] or 0) >= 2, ("S4 %s: closed-loop rises recomputed from %s (%d)"):format(inst.stage, csv, from[csv] or 0))
      local n, cl = 0, 0
      for label in pairs(csv_values(dir .. "/" .. csv)) do
        n = n + 1
        if label:find(", closed loop$") then cl = cl + 1 end
      end
      check.ok(n >= 2 and cl == n, ("S4 %s: every main-variant case is a closed-loop case (%d of %d)"):format(inst.stage, cl, n))
      local set = study.closed_set(inst)
      check.ok(set[1][1] == "base.mount" and set[1][2] == "isolated" and set[2][2] == inst.servo,
        "S4 " .. inst.stage .. ": the main variant's base on its isolators")
    end
  end
  for fig in text:gmatch "!%[.-%]%((.-)%)" do
    check.ok(core.fs_exists(dir .. "/" .. fig), s.id .. ": figure " .. fig .. " exists")
  end
  for data in text:gmatch "`([%w_%.]+%.csv)`" do
    check.ok(core.fs_exists(dir .. "/" .. data), s.id .. ": data " .. data .. " exists")
  end
end
check.ok(nfrom_all >= 6, ("numbers recomputed from the sweeps' CSVs: %d"):format(nfrom_all))
-- htype_paper's too: S1 (4 spreads), S4 (2 rises), S5 (2 values)
check.ok(nfrom_paper >= 8, ("numbers of htype_paper recomputed from its CSVs: %d"):format(nfrom_paper))
-- S5 prints Table 6's verdict on the specification
local p = io.popen(("%q study S5 --quick -o %q 2>&1"):format(exe, base .. "/S5"))
local out = p:read "a"
p:close()
check.ok(out:find("original", 1, true) and out:find("the specification", 1, true), "S5 states the specification: " .. out)
-- the command's errors
p = io.popen(("%q study S9 2>&1; echo rc=$?"):format(exe))
out = p:read "a"
p:close()
check.ok(out:find("no study 'S9'", 1, true) and out:find("rc=1", 1, true), "unknown study: " .. out)
check.done "test_studies"
