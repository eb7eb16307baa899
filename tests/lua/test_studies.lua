-- Every bundled study in its quick mode (`nanostage study S<N> --quick`):
-- it runs from one command and its report has every section, a verdict for
-- each finding, and the figures and data it names. Also the paper-cell parser.
local core = require "nanostage.core"
local study = require "nanostage.study"
local check = require "check"

local c = study.parse_cell "SB↓ Scw↓ Sca↓ (Sca minimal near Δx_bsv ≈ 10 mm)"
check.ok(c.SB == "↓" and c.Scw == "↓" and c.Sca == "↓" and c.St == nil, "paper cell parsed")
c = study.parse_cell "(Δx_Fy↓) St↑"
check.ok(c.St == "↑" and next(c, next(c)) == nil, "a parenthesised condition is not a phase")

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
local base = check.tmpdir "studies"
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
  -- S1-S4: the closed-loop variant beside the open-loop one (issue 8): its trend table in the trend section,
  -- a closed-loop line for every finding, a closed-loop figure
  if s.n >= 1 and s.n <= 4 then
    local trend_sec = text:match "\n## Trend table\n(.-)\n## Findings\n"
    local find_sec = text:match "\n## Findings\n(.-)\n## Figures\n"
    check.ok(trend_sec and trend_sec:find("\n### .-[Cc]losed loop\n") and trend_sec:find("Closed loop (", 1, true)
      and trend_sec:find("Open loop against closed loop", 1, true), s.id .. ": closed-loop trend table beside the open-loop one")
    check.ok(find_sec and find_sec:find("\n### Closed loop\n"), s.id .. ": closed-loop findings")
    local nopen, nclosed = 0, 0
    for _ in (find_sec or ""):gmatch "\n%- %*%*" do nopen = nopen + 1 end
    for _ in (find_sec or ""):gmatch "\n%- closed loop: %*%*[^*]+%*%* %(" do nclosed = nclosed + 1 end
    check.ok(nopen > 0 and nclosed == nopen, ("%s: a closed-loop line for each of the %d findings (%d)"):format(s.id, nopen, nclosed))
    check.ok(text:find("_closed.png", 1, true), s.id .. ": a closed-loop figure")
    check.ok(out:find("closed loop:", 1, true), s.id .. ": the closed-loop verdicts printed: " .. out)
  end
  for fig in text:gmatch "!%[.-%]%((.-)%)" do
    check.ok(core.fs_exists(dir .. "/" .. fig), s.id .. ": figure " .. fig .. " exists")
  end
  for data in text:gmatch "`([%w_%.]+%.csv)`" do
    check.ok(core.fs_exists(dir .. "/" .. data), s.id .. ": data " .. data .. " exists")
  end
end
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
