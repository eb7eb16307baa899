-- Assertions for the Lua tests: each failure raises an error (the test exits
-- non-zero); counts are printed by check.done().
local M = { checks = 0, bad = 0 }

function M.ok(cond, what)
  M.checks = M.checks + 1
  if not cond then error("check failed: " .. tostring(what), 2) end
end

-- |got − want| ≤ tol
function M.near(got, want, tol, what)
  M.checks = M.checks + 1
  if not (math.abs(got - want) <= tol) then
    error(("%s: got %.17g, want %.17g (tol %g)"):format(what, got, want, tol), 2)
  end
end

-- fn(...) must raise an error whose message contains every string in subs;
-- returns the message
function M.raises(subs, fn, ...)
  M.checks, M.bad = M.checks + 1, M.bad + 1
  local ok, msg = pcall(fn, ...)
  if ok then error("expected an error containing '" .. table.concat(subs, "', '") .. "'", 2) end
  msg = tostring(msg)
  for _, s in ipairs(subs) do
    if not msg:find(s, 1, true) then error(("message %q lacks %q"):format(msg, s), 2) end
  end
  return msg
end

-- got == want
function M.eq(got, want, what)
  M.checks = M.checks + 1
  if got ~= want then error(("%s: expected %s, got %s"):format(what, tostring(want), tostring(got)), 2) end
end

-- got is a number with |got − want| ≤ rel·|want|
function M.rel(got, want, rel, what)
  M.checks = M.checks + 1
  if type(got) ~= "number" or not (math.abs(got - want) <= rel * math.abs(want)) then
    error(("%s: got %s, want %.17g (rel %g)"):format(what, tostring(got), want, rel), 2)
  end
end

-- s is a string containing every string in subs
function M.contains(s, subs, what)
  M.checks = M.checks + 1
  for _, sub in ipairs(subs) do
    if type(s) ~= "string" or not s:find(sub, 1, true) then
      error(("%s: %q lacks %q"):format(what, tostring(s), sub), 2)
    end
  end
end

-- fn(...) must return nil and a string message containing every string in subs (a bad-input case); returns the message
function M.rejects(subs, fn, ...)
  M.checks, M.bad = M.checks + 1, M.bad + 1
  local got, msg = fn(...)
  if got ~= nil then error(("expected nil and a message containing '%s', got %s"):format(table.concat(subs, "', '"), tostring(got)), 2) end
  if type(msg) ~= "string" then error("rejected without a message", 2) end
  for _, s in ipairs(subs) do
    if not msg:find(s, 1, true) then error(("message %q lacks %q"):format(msg, s), 2) end
  end
  return msg
end

-- some string in the list problems contains every string in subs (a bad-input case); returns it
function M.has_problem(problems, subs)
  M.checks, M.bad = M.checks + 1, M.bad + 1
  for _, p in ipairs(problems) do
    local all = true
    for _, s in ipairs(subs) do
      if not p:find(s, 1, true) then all = false break end
    end
    if all then return p end
  end
  error(("no problem contains '%s'; problems:\n%s"):format(table.concat(subs, "' and '"), table.concat(problems, "\n")), 2)
end

-- the convergence criterion of docs/MODEL.md §5: every min, max, mean and std of
-- each signal in each group of metrics `a` is within 1 % or 1e-11 (0.01 nm /
-- nrad) of `b` (the run at tighter tolerances); returns the largest change
function M.converged(a, b, signals, groups)
  local worst = 0
  for _, s in ipairs(signals) do
    for _, g in ipairs(groups or { "SB", "PE" }) do
      for _, k in ipairs { "min", "max", "mean", "std" } do
        local x, y = a[s][g][k], b[s][g][k]
        M.near(x, y, math.max(0.01 * math.abs(y), 1e-11), ("%s %s %s converged"):format(s, g, k))
        worst = math.max(worst, math.abs(x - y))
      end
    end
  end
  return worst
end

local made = {}

-- a fresh temporary directory, removed with everything in it by check.done()
function M.tmpdir(tag)
  local base = os.getenv "NS_TEST_TMP" or "/tmp"
  local core = require "nanostage.core"
  local dir = ("%s/%s.%d.%d"):format(base, tag or "t", os.time(), math.random(1, 1e9))
  assert(core.fs_mkdir_p(dir))
  made[#made + 1] = dir
  return dir
end

-- removes path and, for a directory, everything below it; a symbolic link is
-- removed, never followed (os.remove unlinks it, or removes an empty directory)
function M.rmtree(path)
  local core = require "nanostage.core"
  if os.remove(path) then return end
  if core.fs_isdir(path) then
    for _, name in ipairs(core.fs_list(path) or {}) do M.rmtree(path .. "/" .. name) end
  end
  core.fs_remove(path)
end

function M.write(path, text)
  local f = assert(io.open(path, "w"))
  f:write(text)
  f:close()
  return path
end

-- q(s): s quoted for a POSIX shell
function M.q(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

-- sh(cmd) -> output (stdout and stderr), exit status of a shell command
function M.sh(cmd)
  local p = io.popen("( " .. cmd .. " ) 2>&1; echo \"rc=$?\"")
  local out = p:read "a"
  p:close()
  local code = tonumber(out:match "rc=(%d+)\n?$")
  return out:gsub("rc=%d+\n?$", ""), code
end

-- read(path) -> the file's bytes, or nil when it cannot be opened
function M.read(path)
  local f = io.open(path, "rb")
  if not f then return nil end
  local s = f:read "a"
  f:close()
  return s
end

function M.done(name)
  for _, dir in ipairs(made) do M.rmtree(dir) end
  print(("%s: %d checks passed (%d bad-input cases)"):format(name, M.checks, M.bad))
end

return M
