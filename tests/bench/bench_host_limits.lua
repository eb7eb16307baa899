-- Benchmark: the host's limits end to end, each in a child process: how fast
-- `nanostage check` rejects an alias bomb and a 200k-deep stage file (process
-- start included; target < 100 ms), how long after the --timeout the host
-- exits, and how long a Ctrl-C takes to stop a long simulation.
-- Run: nanostage run tests/bench/bench_host_limits.lua (NANOSTAGE_EXE or build/nanostage)
local ns = require "nanostage"
local core = ns.core
local root = arg[0]:match "^(.-)/?tests/bench/[^/]*$" -- the source tree
root = root == "" and "." or root
local exe = os.getenv "NANOSTAGE_EXE" or (root .. "/build/nanostage")
local clock = core.proc_clock

local function sh(cmd)
  local t0 = clock()
  local p = io.popen("( " .. cmd .. " ) 2>&1; echo rc=$?")
  local out = p:read "a"
  p:close()
  return clock() - t0, out
end

local function temp(text)
  local name = os.tmpname()
  local f = assert(io.open(name .. ".yaml", "wb"))
  f:write(text)
  f:close()
  os.remove(name)
  return name .. ".yaml"
end

local function best(reps, cmd)
  local b, out = math.huge, nil
  for _ = 1, reps do
    local dt, o = sh(cmd)
    if dt < b then b, out = dt, o end
  end
  return b, out
end

local bomb = { "kind: stage", "name: bomb", "template: htype", 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]' }
for i = 1, 8 do
  local p, t = string.char(96 + i), string.char(97 + i)
  bomb[#bomb + 1] = ("%s: &%s [%s*%s]"):format(t, t, ("*" .. p .. ","):rep(8), p)
end
local cases = {
  { "check: alias bomb stage file", temp(table.concat(bomb, "\n") .. "\n") },
  { "check: 200k-deep stage file", temp("kind: stage\nname: deep\ntemplate: htype\nparams: " .. ("["):rep(200000) .. ("]"):rep(200000) .. "\n") },
  { "check: a good stage file", root .. "/library/stages/htype_reference.yaml" },
}
local base = best(5, ("%s --version"):format(exe))
print(("%-36s %8.1f ms"):format("host start (--version)", base * 1e3))
for _, c in ipairs(cases) do
  local dt, out = best(5, ("%s check %s"):format(exe, c[2]))
  print(("%-36s %8.1f ms   %s"):format(c[1], dt * 1e3, (out:match "nanostage: [^\n]*" or out:match "[^\n]*: ([^\n]*)" or "")))
  if c[2]:find "^/tmp/" then os.remove(c[2]) end
end

local loop = temp "while true do end\n"
local dt = best(3, ("%s --timeout 0.5 run %s"):format(exe, loop))
print(("%-36s %8.1f ms after the limit"):format("--timeout 0.5 on an infinite loop", (dt - 0.5) * 1e3))
os.remove(loop)

local long = root .. "/tests/lua/fixtures/reliability/long"
dt = best(3, ("NANOSTAGE_PATH=%s %s simulate tfx_long -o /tmp/ns_bench_sigint & p=$!; sleep 1; kill -INT $p; wait $p"):format(long, exe))
print(("%-36s %8.1f ms after the signal"):format("Ctrl-C during a long simulation", (dt - 1) * 1e3))
