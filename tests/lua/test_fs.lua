-- Tests of core.fs_*: listing, mkdir -p, atomic writes and their cleanup on failure.
local core = require "nanostage.core"

local check = require "check"

-- a fresh directory under the test tmp dir (NS_TEST_TMP from CTest) or /tmp
local root = check.tmpdir "test_fs" .. "/fs"

check.ok(core.fs_mkdir_p(root .. "/a/b/c") == true, "mkdir_p")
check.ok(core.fs_mkdir_p(root .. "/a/b/c") == true, "mkdir_p of an existing directory")
check.ok(core.fs_isdir(root .. "/a/b"), "isdir")
check.ok(not core.fs_isdir(root .. "/nope"), "isdir of nothing")
check.ok(not core.fs_exists(root .. "/nope"), "exists of nothing")

-- atomic writes: content replaced whole, no temporary left
check.ok(core.fs_write_atomic(root .. "/a/f.txt", "first") == true, "write")
check.ok(core.fs_write_atomic(root .. "/a/f.txt", "second\0binary") == true, "overwrite")
local f = assert(io.open(root .. "/a/f.txt", "rb"))
check.ok(f:read "a" == "second\0binary", "content after overwrite")
f:close()
check.ok(core.fs_exists(root .. "/a/f.txt"), "exists")
local names = core.fs_list(root .. "/a")
check.ok(#names == 2 and names[1] == "b" and names[2] == "f.txt", "list sorted, without . and ..")

-- failures: nil, message with strerror; the temporary is removed
local r, err = core.fs_write_atomic(root .. "/a/b", "x")   -- rename over a directory
check.ok(r == nil, "write over a directory fails")
check.contains(err, { "cannot write '" .. root .. "/a/b': Is a directory" }, "write over a directory")
r, err = core.fs_write_atomic(root .. "/missing/f.txt", "x")
check.contains(err, { "No such file or directory" }, "write into a missing directory")
r, err = core.fs_list(root .. "/missing")
check.ok(r == nil, "list of a missing directory")
check.contains(err, { "cannot list" }, "list of a missing directory")
r, err = core.fs_mkdir_p(root .. "/a/f.txt/sub")
check.contains(err, { "cannot create directory '" .. root .. "/a/f.txt'" }, "mkdir_p through a file")
r, err = core.fs_remove(root .. "/nope")
check.contains(err, { "cannot remove" }, "remove of nothing")
r, err = core.fs_rename(root .. "/nope", root .. "/nope2")
check.contains(err, { "cannot rename" }, "rename of nothing")
for _, n in ipairs(core.fs_list(root .. "/a")) do
  check.ok(not n:find(".tmp.", 1, true) and not n:find "%.tmp$", "temporary file left behind: " .. n)
end

-- disk full, via ulimit -f in a child process: the nanostage host running this
-- test, or a stock lua5.4 that finds nanostage/core.so (skipped otherwise)
local function child_command(script_file)
  local p = io.popen "readlink /proc/$PPID/exe 2>/dev/null"
  local exe = p and p:read "l"
  if p then p:close() end
  if exe and exe:match "/nanostage$" then return ("%q run %q"):format(exe, script_file), "" end
  local so = package.searchpath("nanostage.core", package.cpath)
  if so and os.execute "command -v lua5.4 >/dev/null 2>&1" then
    return ("lua5.4 %q"):format(script_file), ("package.cpath=%q..';'..package.cpath\n"):format(so:gsub("nanostage/core%.so$", "?.so"))
  end
end
local script_file = root .. "/child.lua"
local cmd, prelude = child_command(script_file)
if cmd then
  assert(core.fs_write_atomic(script_file, prelude .. ([[
local c = require "nanostage.core"
local r, e = c.fs_write_atomic(%q, string.rep("x", 200000))
io.write(tostring(r), "|", tostring(e))
]]):format(root .. "/big.bin")))
  local p = assert(io.popen(("sh -c 'ulimit -f 8; trap \"\" XFSZ; exec %s' 2>&1"):format(cmd)))
  local out = p:read "a"
  p:close()
  check.contains(out, { "nil|cannot write '" .. root .. "/big.bin': File too large" }, "write past ulimit -f")
  check.ok(not core.fs_exists(root .. "/big.bin"), "no partial file after a failed write")
  for _, n in ipairs(core.fs_list(root)) do
    check.ok(not n:find(".tmp.", 1, true) and not n:find "%.tmp$", "temporary file left behind: " .. n)
  end
  assert(core.fs_remove(script_file))
else
  print "test_fs: ulimit -f case skipped (neither the nanostage host nor lua5.4 with core.so)"
end

-- wrong arguments raise
check.ok(not pcall(core.fs_write_atomic, root .. "/x"), "write_atomic without data raises")
check.ok(not pcall(core.fs_list), "fs_list() raises")

-- clean up
assert(core.fs_remove(root .. "/a/f.txt"))
assert(core.fs_remove(root .. "/a/b/c"))
-- realpath: symlinks, . and .. resolved; nil, message for nothing
assert(os.execute(("ln -s b '%s/a/link'"):format(root)))
local real = core.fs_realpath(root .. "/a")
check.eq(core.fs_realpath(root .. "/a/link/../link/."), real .. "/b", "realpath through a symlink and ..")
check.eq(core.fs_realpath(root .. "/a/./b/.."), real, "realpath of . and ..")
r, err = core.fs_realpath(root .. "/nope/x")
check.ok(r == nil, "realpath of nothing fails")
check.contains(err, { "cannot resolve '", "No such file or directory" }, "realpath of nothing")
assert(core.fs_remove(root .. "/a/link"))
assert(core.fs_remove(root .. "/a/b"))
assert(core.fs_remove(root .. "/a"))
assert(core.fs_remove(root))
check.ok(not core.fs_exists(root), "temporary directory removed")
check.done "test_fs"
