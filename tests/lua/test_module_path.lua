-- The working directory is never on the module path (docs/INSTALL.md): a
-- nanostage/cli.lua or cjson/safe.lua planted where the user runs the tool
-- never runs, with NANOSTAGE_ROOT unset, stale, or pointing at the build tree;
-- a stale NANOSTAGE_ROOT is an error naming it; the host's package.path and
-- cpath hold absolute entries only, the package's own directory first.
local ns = require "nanostage"
local check = require "check"

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_module_path: NANOSTAGE_EXE not set, skipped"
  return
end
local tmp = check.tmpdir "modpath"
local marker = tmp .. "/PLANTED_CODE_RAN"

local function q(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

-- runs a shell command in the planted directory; output (stdout and stderr), status
local function sh(cmd)
  local p = io.popen(("cd %s && ( %s ) 2>&1; echo \"rc=$?\""):format(q(tmp), cmd))
  local out = p:read "a"
  p:close()
  return out:gsub("rc=%d+\n?$", ""), tonumber(out:match "rc=(%d+)\n?$")
end

-- the planted modules: each writes the marker when loaded
local plant = ("local f = io.open(%q, 'a') f:write(%%q, '\\n') f:close() return {}"):format(marker)
check.ok(ns.core.fs_mkdir_p(tmp .. "/nanostage") and ns.core.fs_mkdir_p(tmp .. "/cjson"), "mkdir")
check.write(tmp .. "/nanostage/cli.lua", plant:format "nanostage/cli.lua")
check.write(tmp .. "/nanostage/init.lua", plant:format "nanostage/init.lua")
check.write(tmp .. "/cjson/safe.lua", plant:format "cjson/safe.lua")
check.write(tmp .. "/dump.json", "{\"format\": 1}\n")
check.write(tmp .. "/paths.lua", "print('PATH=' .. package.path) print('CPATH=' .. package.cpath)\n")

local function planted_ran()
  local f = io.open(marker)
  if not f then return nil end
  local s = f:read "a"
  f:close()
  os.remove(marker)
  return s
end

local prefix = ns.library.installation().prefix
for _, case in ipairs {
  { env = "env -u NANOSTAGE_ROOT", what = "NANOSTAGE_ROOT unset" },
  { env = "NANOSTAGE_ROOT=" .. q(prefix), what = "NANOSTAGE_ROOT the build tree" },
  { env = "env -u NANOSTAGE_ROOT LUA_PATH='./?.lua;;' LUA_CPATH='./?.so;;'", what = "relative LUA_PATH" },
} do
  -- a dump decode (cjson.safe) and every command's start (nanostage.cli)
  local out, code = sh(("%s %s simulate dump.json"):format(case.env, q(exe)))
  check.ok(code == 1 and out:find("model description", 1, true),
    case.what .. ": simulate dump.json fails on the dump, not elsewhere:\n" .. out)
  check.eq(planted_ran(), nil, case.what .. ": planted code ran")
  out, code = sh(("%s %s run paths.lua"):format(case.env, q(exe)))
  check.eq(code, 0, case.what .. ": run paths.lua:\n" .. out)
  check.eq(planted_ran(), nil, case.what .. ": planted code ran")
  local path, cpath = out:match "PATH=([^\n]*)\nCPATH=([^\n]*)"
  check.ok(path and path:find(prefix .. "/share/lua/5.4/?.lua;", 1, true) == 1, case.what .. ": package dir first: " .. out)
  for _, p in ipairs { path, cpath } do
    for e in p:gmatch "[^;]+" do check.ok(e:sub(1, 1) == "/", case.what .. ": relative entry " .. e) end
  end
end

-- a stale NANOSTAGE_ROOT: an error naming it; nothing from the working directory
for _, stale in ipairs { tmp .. "/no_such_prefix", tmp } do
  local out, code = sh(("NANOSTAGE_ROOT=%s %s list"):format(q(stale), q(exe)))
  check.eq(code, 1, "stale NANOSTAGE_ROOT: status")
  check.contains(out, { "no nanostage installation at " .. stale, "(from NANOSTAGE_ROOT)" }, "stale NANOSTAGE_ROOT")
  if stale == tmp then check.contains(out, { stale .. "/share/lua/5.4/nanostage/cli.lua" }, "the file looked for") end
  check.eq(planted_ran(), nil, "stale NANOSTAGE_ROOT: planted code ran")
end

check.done "test_module_path"
