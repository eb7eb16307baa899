-- Study reports: a Markdown document built section by section (setup, trend
-- tables beside the paper's, findings judged by their rules with the numbers
-- beside the paper's sentence, figures, data), written atomically as
-- report.md, with the judged findings as findings.json.
--   local report = require "nanostage.report"
--   local r = report.new("S1 Positions of the driving-force acting points")
--   r:section "Setup"; r:para "..."
--   r:finding{ paper = "§3.1", quote = ..., checks = {{"what", value, ">=", 0.1, fmt = "pct"}}, reason = ... }
--   r:write(dir)
local core = require "nanostage.core"
local rule = require "nanostage.rule"
local api = require "nanostage.api"

local M = {}
local Report = {}
Report.__index = Report

-- the verdicts a finding may carry
M.verdicts = { reproduced = "reproduced", partly = "partly reproduced", ["not reproduced"] = "not reproduced",
               ["not available"] = "not available" }

function M.new(title)
  api.arg("report.new", 1, "title", title, "string")
  return setmetatable({ title = title, parts = { "# " .. title, "" }, findings = {}, closed_findings = {},
                        sections = {} }, Report)
end

function Report:section(name)
  self.sections[#self.sections + 1] = name
  self.parts[#self.parts + 1] = "## " .. name
  self.parts[#self.parts + 1] = ""
  return self
end

function Report:subsection(name)
  self.parts[#self.parts + 1] = "### " .. name
  self.parts[#self.parts + 1] = ""
  return self
end

-- a paragraph (string.format arguments allowed)
function Report:para(fmt, ...)
  self.parts[#self.parts + 1] = select("#", ...) > 0 and fmt:format(...) or fmt
  self.parts[#self.parts + 1] = ""
  return self
end

-- a Markdown table: header = {...}, rows = {{...}, ...}
function Report:table(header, rows)
  local function line(cells)
    local out = {}
    for i, c in ipairs(cells) do out[i] = tostring(c):gsub("|", "\\|") end
    return "| " .. table.concat(out, " | ") .. " |"
  end
  self.parts[#self.parts + 1] = line(header)
  local sep = {}
  for i = 1, #header do sep[i] = "---" end
  self.parts[#self.parts + 1] = "| " .. table.concat(sep, " | ") .. " |"
  for _, r in ipairs(rows) do self.parts[#self.parts + 1] = line(r) end
  self.parts[#self.parts + 1] = ""
  return self
end

-- raw Markdown (e.g. a trend table from nanostage.trend)
function Report:raw(text)
  self.parts[#self.parts + 1] = text
  self.parts[#self.parts + 1] = ""
  return self
end

-- a figure in the report directory: file name relative to it
function Report:figure(file, caption)
  self.parts[#self.parts + 1] = ("![%s](%s)"):format(caption or file, file)
  self.parts[#self.parts + 1] = ""
  if caption then
    self.parts[#self.parts + 1] = "*" .. caption .. "*"
    self.parts[#self.parts + 1] = ""
  end
  return self
end

-- a finding of the paper, judged by its rule (nanostage.rule): {paper = "§3.1"
-- (the paper's section; nil for a finding beyond the paper), quote = "the paper's sentence", claim = "what is
-- judged, in one sentence", checks = {...}, partly = {...} | nil, na = reason
-- | nil, reason = "why, from our numbers"}. The verdict is the rule's output;
-- a finding that carries its own verdict is an error.
local function judged(f, level)
  if f.verdict ~= nil then error("report: a finding's verdict is its rule's output, not an argument", level + 1) end
  local v = rule.verdict(f)
  local lines = { f.paper and ("paper %s: “%s”"):format(f.paper, f.quote or f.claim or "")
    or ("beyond the paper: " .. (f.claim or "")) }
  if f.claim and f.quote and f.claim ~= f.quote then lines[#lines + 1] = "Judged: " .. f.claim end
  lines[#lines + 1] = "Rule: " .. rule.describe(f) .. "."
  if not f.na then lines[#lines + 1] = "Numbers: " .. rule.numbers(f) .. "." end
  if f.reason and f.reason ~= "" then lines[#lines + 1] = "Why: " .. f.reason end
  return v, table.concat(lines, "  \n  ")
end

function Report:finding(f)
  local v, body = judged(f, 2)
  local rec = rule.record(f, v)
  rec.loop = "open"
  self.findings[#self.findings + 1] = rec
  self.parts[#self.parts + 1] = ("- **%s** — %s"):format(M.verdicts[v], body)
  self.parts[#self.parts + 1] = ""
  return v
end

-- the closed-loop verdict of one of the paper's findings beside its open-loop
-- one: the finding as for Report:finding (the same rule on the closed-loop
-- numbers) and open = the open-loop verdict
function Report:closed_finding(f)
  local o = M.verdicts[f.open]
  if not o then error(("report: unknown open-loop verdict '%s'"):format(tostring(f.open)), 2) end
  local v, body = judged(f, 2)
  local rec = rule.record(f, v)
  rec.loop, rec.open = "closed", f.open
  self.closed_findings[#self.closed_findings + 1] = rec
  self.parts[#self.parts + 1] = ("- closed loop: **%s** (%s) — %s"):format(M.verdicts[v],
    v == f.open and "unchanged from open loop" or ("open loop: " .. o), body)
  self.parts[#self.parts + 1] = ""
  return v
end

function Report:text() return table.concat(self.parts, "\n") end

-- writes dir/report.md and dir/findings.json (every judged finding: its
-- paper section and sentence, its checks with their numbers, the verdict);
-- returns the report's path
function Report:write(dir)
  local json = require "nanostage.json"
  local path = dir .. "/report.md"
  local ok, err = core.fs_write_atomic(path, self:text())
  if not ok then error(err, 0) end
  local all = {}
  for _, f in ipairs(self.findings) do all[#all + 1] = f end
  for _, f in ipairs(self.closed_findings) do all[#all + 1] = f end
  ok, err = core.fs_write_atomic(dir .. "/findings.json", json.encode({ title = self.title, findings = all }, true) .. "\n")
  if not ok then error(err, 0) end
  return path
end

return M
