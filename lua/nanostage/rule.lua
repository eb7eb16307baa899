-- Verdict rules of the studies' findings (docs/STUDIES.md): a finding's verdict
-- is the output of a rule over the study's own numbers, never written by hand.
-- A rule is a list of checks, each a number (or a name) compared with a
-- threshold:
--   { "largest Scw change of a slider error over the Δz_Fx sweep", 0.03, ">=", 0.10, fmt = "pct",
--     from = { "spread", "sweeps/drive.x.dz.csv", { "e_x", "e_y" }, "Scw", "maxabs" } }
-- op: "<", "<=", ">", ">=" on numbers, "==" / "~=" on names. fmt: "pct", "count",
-- "ratio" (×), "len" (m → nm/µm), "ang" (rad → nrad/µrad), "s", "num", "name".
-- from (optional): how the number follows from a sweep CSV, so that a test can
-- recompute it (tests/lua/test_studies.lua): {"spread", csv, signals, group, stat}
-- (the largest (max − min)/max across the CSV's cases over the signals, 0 below
-- 0.01 nm / 0.01 nrad), {"value", csv, case, signal, group, stat} or {"rise",
-- csv, case_from, case_to, signals, group, stat} (the largest rise of the metric
-- from one case to the other over the signals, 0 below 0.01 nm / 0.01 nrad).
-- Verdict: "reproduced" when every check holds; "partly" when the finding's
-- `partly` checks all hold (default for two or more checks: at least one check
-- holds); else "not reproduced". A finding with `na` (a reason) is "not available".
local api = require "nanostage.api"

local M = {}

M.OPS = {
  ["<"] = function(a, b) return a < b end, ["<="] = function(a, b) return a <= b end,
  [">"] = function(a, b) return a > b end, [">="] = function(a, b) return a >= b end,
  ["=="] = function(a, b) return a == b end, ["~="] = function(a, b) return a ~= b end,
}
local OP_TEXT = { ["<"] = "<", ["<="] = "≤", [">"] = ">", [">="] = "≥", ["=="] = "=", ["~="] = "≠" }

local function scaled(v, unit_small, unit_large, small)
  local a = math.abs(v)
  if a == 0 then return "0 " .. unit_small end
  if a < small then return ("%.3g %s"):format(v * 1e9, unit_small) end
  return ("%.4g %s"):format(v * 1e6, unit_large)
end
local FMT = {
  pct = function(v) return ("%.0f %%"):format(100 * v) end,
  pct1 = function(v) return ("%.1f %%"):format(100 * v) end,
  count = function(v) return ("%d"):format(v) end,
  ratio = function(v) return v == math.huge and "×∞ (against zero)" or ("×%.2f"):format(v) end,
  len = function(v) return scaled(v, "nm", "µm", 1e-6) end,
  ang = function(v) return scaled(v, "nrad", "µrad", 1e-6) end,
  s = function(v) return ("%.3g s"):format(v) end,
  rate = function(v) return ("%.3g 1/s"):format(v) end,
  num = function(v) return ("%.4g"):format(v) end,
  name = function(v) return v == "—" and "— (no substantial effect)" or tostring(v) end,
}
M.FMT = FMT

-- the kinds of the arguments (api.arg): a check {what, value, op, threshold,
-- fmt = ...} and a finding {checks = {...}, partly = {...}} or {na = reason}
local function comparable(v) return type(v) == "number" or type(v) == "string" end
local CHECK = api.is("a check {what, value, op, threshold} (op one of <, <=, >, >=, ==, ~=)", function(c)
  return type(c) == "table" and type(c[1]) == "string" and (c[2] == nil or comparable(c[2]))
    and type(c[3]) == "string" and M.OPS[c[3]] ~= nil and comparable(c[4])
    and (c.fmt == nil or FMT[c.fmt] ~= nil)
end)
local CHECKS = api.list_of("a list of checks {what, value, op, threshold}", CHECK)
local FINDING = api.is("a finding {checks = {...}, partly = {...}} or {na = reason}", function(f)
  if type(f) ~= "table" then return false end
  if f.na ~= nil then return type(f.na) == "string" end
  return CHECKS.test(f.checks) and (f.partly == nil or CHECKS.test(f.partly))
end)

-- the display of value v in the check's format
function M.show(c, v)
  api.arg("rule.show", 1, "c", c, "table")
  local f = FMT[c.fmt or "num"]
  if not f then error(("rule: unknown format '%s'"):format(api.excerpt(c.fmt)), 3) end
  if v == nil then return "—" end
  if c.fmt == "name" then return f(v) end
  return f(api.arg("rule.show", 2, "v", v, "number"))
end

-- whether check c holds (false when its value is missing or not finite)
function M.holds(c)
  api.arg("rule.holds", 1, "c", c, "table")
  local v, op, ref = c[2], c[3], c[4]
  local f = M.OPS[op]
  if not f then error(("rule: unknown comparison '%s' in check '%s'"):format(tostring(op), tostring(c[1])), 3) end
  if v == nil or (type(v) == "number" and v ~= v) then return false end
  if type(v) ~= type(ref) or not comparable(v) then
    error(("rule: check '%s' compares a %s with a %s"):format(api.excerpt(c[1]), type(v), type(ref)), 3)
  end
  return f(v, ref) and true or false
end

local function all_hold(list)
  for _, c in ipairs(list) do if not M.holds(c) then return false end end
  return true
end

-- the verdict of finding f = {checks = {...}, partly = {...} | nil, na = reason | nil}
function M.verdict(f)
  api.arg("rule.verdict", 1, "f", f, "table")
  if f.na then return "not available" end
  local checks = f.checks
  if not checks or #checks == 0 then error("rule: a finding needs checks (or na = the reason it cannot be judged)", 2) end
  if all_hold(checks) then return "reproduced" end
  if f.partly then
    if #f.partly > 0 and all_hold(f.partly) then return "partly" end
  elseif #checks >= 2 then
    for _, c in ipairs(checks) do if M.holds(c) then return "partly" end end
  end
  return "not reproduced"
end

local LETTERS = "abcdefghijklmnopqrstuvwxyz"
local function letter(i) return LETTERS:sub(i, i) end

local function cond(c, tag)
  return ("(%s) %s %s %s"):format(tag, c[1], OP_TEXT[c[3]], M.show(c, c[4]))
end

-- the rule in words: "reproduced if (a) … and (b) …; partly if …"
function M.describe(f)
  api.arg("rule.describe", 1, "f", f, FINDING)
  if f.na then return "not judged: " .. f.na end
  local parts = {}
  for i, c in ipairs(f.checks) do parts[i] = cond(c, letter(i)) end
  local s = "reproduced if " .. table.concat(parts, " and ")
  if f.partly and #f.partly > 0 then
    local pp = {}
    for i, c in ipairs(f.partly) do pp[i] = cond(c, letter(#f.checks + i)) end
    s = s .. "; partly if " .. table.concat(pp, " and ")
  elseif not f.partly and #f.checks >= 2 then
    s = s .. "; partly if at least one holds"
  end
  return s .. "; otherwise not reproduced"
end

-- the numbers the rule used: "(a) 3 % — holds; (b) 0.2 % — fails"
function M.numbers(f)
  api.arg("rule.numbers", 1, "f", f, FINDING)
  if f.na then return "" end
  local out, all = {}, {}
  for _, c in ipairs(f.checks) do all[#all + 1] = c end
  for _, c in ipairs(f.partly or {}) do all[#all + 1] = c end
  for i, c in ipairs(all) do
    out[i] = ("(%s) %s%s — %s"):format(letter(i), M.show(c, c[2]), c.at and (" (" .. c.at .. ")") or "",
      M.holds(c) and "holds" or "fails")
  end
  return table.concat(out, "; ")
end

-- the record of a judged finding for findings.json (±math.huge as "inf", "-inf")
function M.record(f, verdict)
  api.arg("rule.record", 1, "f", f, FINDING)
  api.arg("rule.record", 2, "verdict", verdict, "string", true)
  local function rec(list)
    local out = {}
    for i, c in ipairs(list or {}) do
      local function j(v) return v == math.huge and "inf" or (v == -math.huge and "-inf" or v) end
      out[i] = { what = c[1], value = j(c[2]), op = c[3], threshold = j(c[4]), fmt = c.fmt, at = c.at,
                 holds = M.holds(c), from = c.from }
    end
    return out
  end
  return { paper = f.paper, quote = f.quote, claim = f.claim, verdict = verdict, na = f.na, checks = rec(f.checks),
           partly = f.partly and rec(f.partly) or nil, partly_default = (not f.partly and f.checks and #f.checks >= 2) or nil }
end

return M
