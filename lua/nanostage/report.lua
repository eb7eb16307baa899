-- Study reports: a Markdown document built section by section (setup, trend
-- tables beside the paper's, findings marked reproduced or not with their
-- reason, figures, data), written atomically as report.md.
--   local report = require "nanostage.report"
--   local r = report.new("S1 Positions of the driving-force acting points")
--   r:section "Setup"; r:para "..."; r:finding{ claim = ..., verdict = "reproduced", reason = ... }
--   r:write(dir)
local core = require "nanostage.core"

local M = {}
local Report = {}
Report.__index = Report

-- the verdicts a finding may carry
M.verdicts = { reproduced = "reproduced", partly = "partly reproduced", ["not reproduced"] = "not reproduced",
               ["not available"] = "not available in this build" }

function M.new(title)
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

-- a finding of the paper: {claim = "...", verdict = "reproduced" | "partly" |
-- "not reproduced" | "not available", reason = "..." (from our numbers)}
function Report:finding(f)
  local v = M.verdicts[f.verdict]
  if not v then error(("report: unknown verdict '%s'"):format(tostring(f.verdict)), 2) end
  self.findings[#self.findings + 1] = { claim = f.claim, verdict = f.verdict, reason = f.reason }
  self.parts[#self.parts + 1] = ("- **%s** — %s  \n  %s"):format(v, f.claim, f.reason or "")
  self.parts[#self.parts + 1] = ""
  return self
end

-- the closed-loop verdict of one of the paper's findings beside its open-loop
-- one: {claim, verdict, open = the open-loop verdict, reason (from the
-- closed-loop numbers: what changes and why)}
function Report:closed_finding(f)
  local v, o = M.verdicts[f.verdict], M.verdicts[f.open]
  if not v or not o then error(("report: unknown verdict '%s'"):format(tostring(v and f.open or f.verdict)), 2) end
  self.closed_findings[#self.closed_findings + 1] = { claim = f.claim, verdict = f.verdict, open = f.open, reason = f.reason }
  self.parts[#self.parts + 1] = ("- closed loop: **%s** (%s) — %s  \n  %s"):format(v,
    f.verdict == f.open and "unchanged from open loop" or ("open loop: " .. o), f.claim, f.reason or "")
  self.parts[#self.parts + 1] = ""
  return self
end

function Report:text() return table.concat(self.parts, "\n") end

-- writes dir/report.md; returns its path
function Report:write(dir)
  local path = dir .. "/report.md"
  local ok, err = core.fs_write_atomic(path, self:text())
  if not ok then error(err, 0) end
  return path
end

return M
