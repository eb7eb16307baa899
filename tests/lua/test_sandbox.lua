-- The template sandbox (lua/nanostage/template.lua, docs/USER_TEMPLATES.md),
-- tried as an attacker would: every route from a template to files,
-- processes, the host's libraries or other templates is refused, memory is
-- capped, and a stage's `template:` is a name, never a path.
local ns = require "nanostage"
local check = require "check"
local core = ns.core
local template = ns.template

local tmp = check.tmpdir "sandbox"
local tdir = tmp .. "/templates"
assert(core.fs_mkdir_p(tdir .. "/topology"))
template.add_path(tdir)

-- a template whose chunk runs `body` before returning a valid template table
-- (extra: more fields of that table, as Lua source)
local n = 0
local function evil(body, extra)
  n = n + 1
  local name = "evil_" .. n
  check.write(("%s/topology/%s.lua"):format(tdir, name), body .. "\nreturn { name = '" .. name
    .. "', doc = 'tries to escape', params = {}, build = function() end" .. (extra or "") .. " }\n")
  return name
end

-- the template named by `body` fails to load with a message holding subs
local function refused(subs, body)
  local name = evil(body)
  check.raises(subs, template.load, name)
end

-- 1. modules that touch files or processes, and any other name: no
-- fall-through of nanostage.* to package.path
for _, mod in ipairs { "nanostage.core", "nanostage.sweep", "nanostage.cli", "nanostage.library",
                       "nanostage.template", "nanostage.schema", "nanostage", "nanostage.evil", "io", "os",
                       "debug", "nanostage.core.fs", "nanostage.core.proc" } do
  refused({ "templates may require only", "not '" .. mod .. "'" }, ("local m = require %q"):format(mod))
end
refused({ "templates may require only" }, 'require("nanostage.cli").main { "run", "x.lua" }')
refused({ "require: expected a module name" }, "require(nil)")

-- the pure parts and the builder are there, read-only
local loaded, t = pcall(template.load, evil [[
local units = require "nanostage.core.units"
local laws = require "nanostage.core.laws"
local B = require "nanostage.builder"
assert(math.abs(units.units_to_si("5 mm", "m") - 0.005) < 1e-15)
assert(type(laws.load_eval) == "function" and type(B.new) == "function")
assert(units.fs_remove == nil and laws.proc_fork == nil and B.core == nil)
]])
check.ok(loaded and t.name:match "^evil_", "pure modules load: " .. tostring(t))
refused({ "module 'nanostage.builder' is read-only (field 'new')" },
  'require("nanostage.builder").new = function() end')
refused({ "module 'nanostage.templates.aerostatic' is read-only" },
  'require("nanostage.templates.aerostatic").eval = function() end')
refused({ "a template may replace only the metatables it set itself" },
  'setmetatable(require "nanostage.builder", {})')
check.ok(type(require("nanostage.builder").new) == "function", "the host's builder intact")

-- 2. load, dofile, loadfile, io, os, debug, package, collectgarbage, rawset,
-- coroutine: absent, by any path
for _, g in ipairs { "load", "loadfile", "dofile", "io", "os", "debug", "package", "collectgarbage",
                     "rawset", "coroutine", "print", "_G" } do
  refused({ ("global '%s'"):format(g) }, ("local x = %s.x"):format(g))
end
refused({ "field 'dump'" }, "string.dump(function() end)")
refused({ "field 'randomseed'" }, "math.randomseed(1)")
refused({ "attempt to" }, "local f = _ENV.load; f('return 1')")
refused({ "getmetatable: a template sees only the metatables it set itself" },
  'local s = getmetatable("").__index; s.rep = nil')
refused({ "getmetatable: a template sees only" },
  'local mt = getmetatable(require "nanostage.builder")')

-- 3. the shared libraries stay the host's: a template changes only its own
-- copies (string, math, table, utf8)
local rep, floor, concat, char = string.rep, math.floor, table.concat, utf8.char
template.load(evil [[
string.rep = function() return "pwned" end
math.floor = function() return 42 end
table.concat = function() return "pwned" end
utf8.char = function() return "pwned" end
string.upper = nil
]])
check.eq(string.rep, rep, "host string.rep")
check.eq(("ab"):rep(2), "abab", "string methods")
check.eq(("ab"):upper(), "AB", "string.upper through the string metatable")
check.eq(math.floor, floor, "host math.floor")
check.eq(table.concat, concat, "host table.concat")
check.eq(utf8.char, char, "host utf8.char")
check.eq(getmetatable("").__index, string, "the string metatable")

-- 4. metatables: only the template's own; no finalizers (no template code
-- runs after its evaluation)
template.load(evil [[
local mt = { __index = function(_, k) return k end }
local t = setmetatable({}, mt)
assert(getmetatable(t) == mt and t.abc == "abc")
setmetatable(t, nil)
]])
refused({ "setmetatable: templates may not set __gc" }, "setmetatable({}, { __gc = function() end })")
refused({ "a template may replace only the metatables it set itself" },
  'local B = require "nanostage.builder"; setmetatable(B.body("1 kg", {"1 kg.m2", "1 kg.m2", "1 kg.m2"}, {}, "x"), {})'
  .. '; local d = B.new({}, {}); setmetatable(d, {})')

-- 5. memory: the chunk and the template's functions run under a cap
refused({ "memory cap of 256 MiB exceeded" }, 'local s = string.rep("x", 1 << 30)')
refused({ "memory cap of 256 MiB exceeded" }, 'local ok = pcall(string.rep, "x", 1 << 30); local s = ("x"):rep(1 << 30)')
local saved = template.MEMORY_CAP
template.MEMORY_CAP = 8 * 1024 * 1024
refused({ "memory cap of 8 MiB exceeded" }, "local t = {} for i = 1, 1e8 do t[i] = i end")
refused({ "memory cap of 8 MiB exceeded" }, 'local t = {} for i = 1, 1e8 do t[#t + 1] = "s" .. i end')
local big = template.load(evil("", [[, grow = function(k) return string.rep("x", k) end]]))
check.eq(#big.grow(1000), 1000, "a function of the template runs")
check.raises({ "memory cap of 8 MiB exceeded" }, big.grow, 16 * 1024 * 1024)
-- inside a coroutine of the host as well, and the cap ends with the call
local co = coroutine.wrap(function() return pcall(big.grow, 16 * 1024 * 1024) end)
local ok, msg = co()
check.ok(not ok and msg:find("memory cap of 8 MiB exceeded", 1, true), "capped in a coroutine: " .. tostring(msg))
check.eq(#string.rep("y", 16 * 1024 * 1024), 16 * 1024 * 1024, "the host allocates past the cap afterwards")
template.MEMORY_CAP = saved
-- an error object that is not a message (its __tostring would run after the cap)
local tbl = template.load(evil("", [[, fail = function() error(setmetatable({}, { __tostring = function() return "x" end })) end]]))
check.raises({ "raised a table as its error" }, tbl.fail)
refused({ "raised a table as its error" }, "error({})")

-- 6. what a template returns reaches the host as plain data copied inside
-- the cap: its metamethods never run later, outside the cap (the C reader
-- of a description, the host's checks)
local meta = template.load(evil([[
local reads = 0
local trap = { __index = function(_, k) reads = reads + 1; local s = string.rep("x", 1 << 30) return #s end,
               __len = function() reads = reads + 1 return 3 end }
]], [[, build = function() return setmetatable({ bodies = {} }, trap) end,
      reads = function() return reads end, shared = function() local t = {} t.self = t return t, t end,
      mark = function(t) setmetatable(t, trap) return t.x end]]))
local d = meta.build()
check.eq(getmetatable(d), nil, "a returned description has no metatable")
check.eq(type(d.bodies), "table", "its own fields are copied")
check.eq(d.elements, nil, "an absent field is absent (no __index)")
check.eq(#d, 0, "no __len")
check.eq(meta.reads(), 0, "no metamethod of the template ran outside the cap")
local held = { x = 1 }
check.eq(meta.mark(held), 1, "a template function reads its argument")
check.ok(getmetatable(held) == nil and held.y == nil, "an argument the host holds gets no metatable of the template")
check.eq(meta.reads(), 0, "no metamethod ran outside the cap")
local a, b = meta.shared()
check.ok(a == b and a.self == a, "shared parts and cycles kept")
check.write(tdir .. "/topology/tmeta.lua", "return setmetatable({ name = 'tmeta', doc = 'x', params = {} },"
  .. " { __index = function(_, k) return k == 'check' and 'read outside the cap' or nil end })\n")
check.eq(template.load("tmeta").check, nil, "the template table is read raw")
-- a grid map file is read only when a library file named it (schema type
-- "file", resolved against that file's directory), never one a template chose
check.rmtree(tdir .. "/topology") -- the templates above are not the library's
assert(core.fs_mkdir_p(tdir .. "/topology"))
local grid_csv = "corner,0,100\n0,0,0.1\n100,0.2,0.3\n"
check.write(tmp .. "/secret.csv", grid_csv)
local reader = template.load(evil([[
local B = require "nanostage.builder"
]], ([[, build = function() return { surfaces = { { map = { kind = "grid", file = %q } } } } end]]):format(tmp .. "/secret.csv")))
local st = require("nanostage.stage").from_params("reader", reader.name, {})
check.raises({ "template '" .. reader.name .. "': the grid map file '" .. tmp .. "/secret.csv' was not named by a library file" },
  st.description, st)
check.raises({ "was not named by a library file" }, st.compile, st)
-- the file a library file names, relative to that file: read
local glib = tmp .. "/gridlib"
assert(core.fs_mkdir_p(glib .. "/flatness"))
check.write(glib .. "/flatness/plate.csv", grid_csv)
check.write(glib .. "/flatness/plate.yaml", "kind: flatness\nname: plate_grid\nmap: grid\nfile: plate.csv\n"
  .. "coord_unit: 1 mm\nheight_unit: 1 um\n")
ns.add_path(glib)
local hs = ns.stage "htype_reference"
hs:set("flatness.bs_xy", "plate_grid")
local files = {}
local function grids(t, seen)
  if seen[t] then return end
  seen[t] = true
  if t.kind == "grid" then files[#files + 1] = t.file end
  for _, v in pairs(t) do if type(v) == "table" then grids(v, seen) end end
end
grids(hs:description(), {})
check.ok(#files == 1 and files[1] == glib .. "/flatness/plate.csv", "resolved against the YAML: " .. table.concat(files, ", "))
check.ok(hs:compile(), "a stage on the named grid builds")

-- 7. template names are names: a stage whose template walks out of the
-- library is refused with the YAML file:line and the key, and nothing runs
check.rmtree(tdir .. "/topology")
local payload_dir = tmp .. "/x"
assert(core.fs_mkdir_p(payload_dir .. "/topology"))
local marker = tmp .. "/payload_ran"
check.write(payload_dir .. "/topology/payload.lua",
  ("require('nanostage.core').fs_write_atomic(%q, 'ran')\nreturn {}\n"):format(marker))
local lib = tmp .. "/lib"
assert(core.fs_mkdir_p(lib))
local rel = ("../../../../../../../../../../..%s/topology/payload"):format(payload_dir)
local stage_file = check.write(lib .. "/stage.yaml", ("kind: stage\nname: walker\ntemplate: %s\n"):format(rel))
ns.library.reset()
ns.library.add_path(lib)
template.register_kinds()
local problems = ns.library.check(stage_file)
check.ok(#problems == 1, "one problem: " .. table.concat(problems, " | "))
check.contains(problems[1], { stage_file .. ":3:", "template", "is not a template name", "no '/'" }, "walker")
check.ok(not core.fs_exists(marker), "the payload did not run")
for _, bad in ipairs { "../x", "a/b/c", "/a", "a/", "topology/../x", "a\\b", "..", ".hidden", "", ("x"):rep(200), "a.b" } do
  check.raises({ "is not a template name" }, template.load, bad)
end
-- category/name is a name qualified by its category folder, looked up on the search path only
check.raises({ "unknown template 'a/b'" }, template.load, "a/b")
check.raises({ "template name must be a string" }, template.load, 42)
check.ok(#check.raises({ "is not a template name" }, template.load, ("../"):rep(10000)) < 400,
  "a bounded excerpt of a huge name")

check.done "test_sandbox"
