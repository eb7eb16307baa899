-- The command line (lua/nanostage/cli.lua): every command answers --help with
-- usage, arguments, options with defaults and an example; an unknown option is
-- refused with the list of the valid ones; the man page has every command;
-- stack traces only with --traceback, the one-line message naming the user's
-- script file:line.
local check = require "check"
local cli = require "nanostage.cli"

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_cli: NANOSTAGE_EXE not set, skipped"
  return
end
local tmp = check.tmpdir "cli"

local function q(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end
local function sh(cmd)
  local p = io.popen("( " .. cmd .. " ) 2>&1; echo \"rc=$?\"")
  local out = p:read "a"
  p:close()
  return out:gsub("rc=%d+\n?$", ""), tonumber(out:match "rc=(%d+)\n?$")
end

local names = {}
for name in pairs(cli.commands) do names[#names + 1] = name end
table.sort(names)
check.ok(#names >= 10, "commands: " .. table.concat(names, " "))
local man = sh(q(exe) .. " help --man")
for _, name in ipairs(names) do
  for _, h in ipairs { "--help", "-h" } do
    local out, code = sh(("%s %s %s"):format(q(exe), name, h))
    check.eq(code, 0, name .. " " .. h .. ": status\n" .. out)
    check.ok(out:find("usage: nanostage " .. name, 1, true) == 1, name .. " " .. h .. ": usage first\n" .. out)
    check.contains(out, { "\noptions:\n", "-h, --help", "\nexample:\n  " }, name .. " --help")
  end
  local out, code = sh(("%s %s --no-such-option"):format(q(exe), name))
  check.eq(code, 2, name .. " --no-such-option: status\n" .. out)
  check.contains(out, { ("nanostage: %s: unknown option '--no-such-option' (valid: "):format(name), "--help" },
    name .. " --no-such-option")
  check.contains(man, { ".SS nanostage " .. name:gsub("%-", "\\-") }, "man page")
end
-- the options with values list their defaults
local out = sh(q(exe) .. " simulate --help")
check.contains(out, { "STAGE|DUMP.json", "-o, --output DIR", "(default: out/STAGE)", "--integrator NAME" }, "simulate --help")
out = sh(q(exe) .. " study --help")
check.contains(out, { "--quick", "--workers N", "(default: out/studies/S<N>)" }, "study --help")
check.contains(sh(q(exe) .. " help run"), { "usage: nanostage run SCRIPT [-o DIR] [ARGS...]" }, "help run")
check.contains(man, { ".TH NANOSTAGE 1", ".SH ENVIRONMENT", "NANOSTAGE_ROOT", "\\-\\-traceback" }, "man page")

-- a missing argument, an extra argument, an option without its value: usage errors (2)
local code
out, code = sh(q(exe) .. " simulate")
check.ok(code == 2 and out:find("simulate: which STAGE|DUMP.json?", 1, true), "simulate without a stage\n" .. out)
out, code = sh(q(exe) .. " dump a b")
check.ok(code == 2 and out:find("dump: unexpected argument 'b'", 1, true), "dump a b\n" .. out)
out, code = sh(q(exe) .. " simulate htype_reference -o")
check.ok(code == 2 and out:find("option -o needs a value (DIR)", 1, true), "-o without a value\n" .. out)
out, code = sh(q(exe) .. " no_such_command")
check.ok(code == 2 and out:find("unknown command 'no_such_command' (commands: run, simulate", 1, true), out)

-- run: the words after SCRIPT are the script's, -o is the tool's
local script = check.write(tmp .. "/args.lua", "print(table.concat(arg, ',') .. '|' .. tostring(require('nanostage').output('none')))\n")
out, code = sh(("%s run %s --x 1 -o %s y"):format(q(exe), q(script), q(tmp .. "/o")))
check.ok(code == 0 and out:find("--x,1,y|" .. tmp .. "/o", 1, true), "run's script arguments\n" .. out)

-- errors: one line naming the script's file:line; the stack only with --traceback
local bad = check.write(tmp .. "/bad.lua", "local ns = require 'nanostage'\nlocal s = ns.stage 'htype_reference'\n"
  .. "s:set('drive.y.nosuch', '5 mm')\n")
out, code = sh(("%s run %s"):format(q(exe), q(bad)))
check.eq(code, 1, "error status")
check.contains(out, { "bad.lua:3: ", "no parameter 'drive.y.nosuch'" }, "the script's file:line")
check.ok(not out:find("stack traceback", 1, true) and select(2, out:gsub("\n", "")) == 1, "one line:\n" .. out)
out, code = sh(("%s --traceback run %s"):format(q(exe), q(bad)))
check.ok(code == 1 and out:find("stack traceback:", 1, true) and out:find("stage.lua:%d+: in"), "--traceback\n" .. out)
local inner = check.write(tmp .. "/inner.lua", "local f = function() return nil + 1 end\nf()\n")
out = sh(("%s run %s"):format(q(exe), q(inner)))
check.contains(out, { "inner.lua:1: attempt to perform arithmetic" }, "a script's own error")
check.ok(not out:find("stack traceback", 1, true), "no traceback by default")

-- describe COMPONENT: the parameters as written, the load curve, the stiffest
-- point (analytic for a Richards curve F = a/(1 + exp(b - c h))^(1/d): the
-- inflection at exp(b - c h) = d, h = (b - ln d)/c), a suggestion for a typo
out, code = sh(q(exe) .. " describe orifice_40mm_5bar")
check.eq(code, 0, "describe a bearing\n" .. out)
check.contains(out, { "bearing orifice_40mm_5bar", "orifice_40mm_5bar.yaml:", "richards.a", "212.70 N", "load curve" },
  "describe orifice_40mm_5bar")
local h_peak = tonumber(out:match "stiffest point: ([%d.]+) um")
check.near(h_peak, (-6.723 - math.log(5.384)) / -1.085, 1e-3, "stiffest point of orifice_40mm_5bar (um)")
out, code = sh(q(exe) .. " describe orifice_40mm_5bra")
check.ok(code == 1 and out:find("no template or library component 'orifice_40mm_5bra' (did you mean 'orifice_40mm_5bar'?)",
  1, true), "describe with a typo\n" .. out)
check.contains(sh(q(exe) .. " describe htype"), { "htype: ", "drive.y.dx" }, "describe a template")

-- bearing fit: points of a known Richards curve give back its coefficients,
-- and the YAML written is a library bearing as it is
local lib = tmp .. "/lib"
check.ok(require("nanostage.core").fs_mkdir_p(lib), "mkdir")
local rows = { "gap_um,load_N" }
local A, B, C, D = 212.7, -6.723, -1.085, 5.384
for h = 3, 15, 0.5 do rows[#rows + 1] = ("%.17g,%.17g"):format(h, A / (1 + math.exp(B - C * h)) ^ (1 / D)) end
local csv = check.write(tmp .. "/points.csv", table.concat(rows, "\n") .. "\n")
out, code = sh(("%s bearing fit %s --name fitted_pad -o %s"):format(q(exe), q(csv), q(lib .. "/fitted_pad.yaml")))
check.eq(code, 0, "bearing fit\n" .. out)
out, code = sh(("%s bearing fit %s --name fitted_table --model table -o %s"):format(q(exe), q(csv),
  q(lib .. "/fitted_table.yaml")))
check.eq(code, 0, "bearing fit --model table\n" .. out)
out, code = sh(("%s check %s"):format(q(exe), q(lib)))
check.eq(code, 0, "the fitted YAML passes check\n" .. out)
local library = require("nanostage").library
library.add_path(lib)
local fitted = library.load("bearing", "fitted_pad")
for k, want in pairs { a = A, b = B, c = C, d = D } do
  check.rel(fitted.richards[k], want, 1e-6, "fitted " .. k)
end
check.near(fitted.valid[1], 3e-6, 1e-15, "valid from the points")
local tab = library.load("bearing", "fitted_table")
check.eq(#tab.table.h, #rows - 1, "table points")
check.rel(tab.table.F[1], A / (1 + math.exp(B - C * 3)) ^ (1 / D), 1e-9, "table load at 3 um")
out, code = sh(("%s bearing fit %s"):format(q(exe), q(csv)))
check.ok(code == 2 and out:find("which name? (--name NAME)", 1, true), "bearing fit without --name\n" .. out)
local bad = check.write(tmp .. "/bad.csv", "gap,load\n1,2\n")
out, code = sh(("%s bearing fit %s --name x"):format(q(exe), q(bad)))
check.ok(code == 1 and out:find("bad.csv:1:1: expected the header 'gap_um,load_N'", 1, true), "a bad CSV\n" .. out)

check.done "test_cli"
