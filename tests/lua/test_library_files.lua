-- The library's files as the commands see them (docs/LIBRARY.md, "Search
-- path"): a user file that overrides a bundled component and does not parse
-- is an error for every command that reads the library (never a silent
-- fallback to the bundled one), a new component that does not parse is named
-- with its file:line:col (not "unknown stage"), and a walk over symlink loops
-- ends, listing every directory once.
local ns = require "nanostage"
local check = require "check"
local q, sh = check.q, check.sh
local core = ns.core

local tmp = check.tmpdir "libfiles"

-- a broken override of the bundled htype_reference, and a broken new stage
local broken = tmp .. "/broken"
assert(core.fs_mkdir_p(broken))
local override = check.write(broken .. "/htype_reference.yaml",
  "kind: stage\nname: htype_reference\nbase: htype_reference\nparams:\n  beam: {mass: [20 kg}\n")
local fresh = tmp .. "/fresh"
assert(core.fs_mkdir_p(fresh))
local newfile = check.write(fresh .. "/tfx_new.yaml", "kind: stage\nname: tfx_new\ntemplate: htype\nparams: {beam: {mass: 2\n")

local good = tmp .. "/good"
assert(core.fs_mkdir_p(good))
check.write(good .. "/p.yaml", "kind: bearing\nname: tfx_good_pad\nbase: orifice_40mm_5bar\n")

ns.library.reset()
ns.add_path(broken)
check.raises({ "the component library cannot be used until this file is fixed or removed", override .. ":5:" },
  ns.stage, "htype_reference")
check.raises({ override .. ":5:" }, ns.stage, "single_axis_reference") -- any component: the library is broken
ns.library.reset()
ns.add_path(fresh)
check.raises({ newfile .. ":" }, ns.stage, "tfx_new")
ns.library.reset()

local exe = os.getenv "NANOSTAGE_EXE"
if exe then
  for _, c in ipairs {
    { broken, override, "dump htype_reference" }, { broken, override, "simulate htype_reference -o " .. q(tmp .. "/sim") },
    { broken, override, "list stage" }, { broken, override, "check " .. q(good) },
    { fresh, newfile, "dump tfx_new" },
  } do
    local out, code = sh(("NANOSTAGE_PATH=%s %s --timeout 60 %s"):format(q(c[1]), q(exe), c[3]))
    check.ok(code == 1, ("'%s' with a broken library file: status %s\n%s"):format(c[3], tostring(code), out))
    check.contains(out, { c[2] .. ":" }, "'" .. c[3] .. "' names the broken file")
    check.ok(not out:find("unknown stage", 1, true), "not an unknown stage: " .. out)
  end
  check.ok(not core.fs_exists(tmp .. "/sim/summary.json"), "no result from the bundled stage behind the broken override")

  -- symlink loops: every directory listed once, in bounded time
  local loops = tmp .. "/loops"
  assert(core.fs_mkdir_p(loops .. "/sub/deeper"))
  check.write(loops .. "/sub/deeper/p.yaml", "kind: bearing\nname: tfx_loop_pad\nbase: orifice_40mm_5bar\n")
  for _, l in ipairs { { ".", "self" }, { ".", "again" }, { "..", "sub/up" }, { "../..", "sub/deeper/top" },
                       { "deeper", "sub/side" } } do
    sh(("ln -s %s %s"):format(q(l[1]), q(loops .. "/" .. l[2])))
  end
  local t0 = core.proc_clock()
  local out, code = sh(("%s --timeout 60 check %s"):format(q(exe), q(loops)))
  check.ok(code == 0 and out:find("ok: " .. loops, 1, true), "check over symlink loops: status " .. tostring(code) .. "\n" .. out)
  out, code = sh(("NANOSTAGE_PATH=%s %s --timeout 60 list bearing"):format(q(loops), q(exe)))
  check.ok(code == 0 and out:find("tfx_loop_pad", 1, true), "list over symlink loops (no duplicate): " .. out)
  print(("test_library_files: two commands over 5 symlink loops in %.2f s"):format(core.proc_clock() - t0))
end

check.done "test_library_files"
