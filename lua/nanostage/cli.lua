-- The nanostage command line; `nanostage --help` lists the commands.
local M = {}

local USAGE = [[
usage: nanostage COMMAND [ARGS]

  run SCRIPT [-o DIR] [ARGS...]   run a Lua design script (ns.output() gives DIR)
  simulate STAGE|DUMP.json [-o DIR] [--integrator NAME]
                                  simulate a library stage instance (or a model
                                  dump) on its default trajectory; writes
                                  DIR/timeseries.csv and DIR/summary.json
  dump STAGE [-o FILE]            the compiled model as JSON (docs/DUMP.md)
  check PATH...                   validate library YAML files or directories
  describe TEMPLATE               the parameters of a template
  modes STAGE [-o DIR] [-n N] [--fmin HZ] [--fmax HZ] [--no-frf]
                                  natural frequencies, damping, mode shapes and
                                  frequency responses at the static equilibrium
  list [KIND]                     the library's components (or templates)
  study S<N>|all [--quick] [-o DIR] [--workers N]
                                  run a bundled study (examples/studies/); its
                                  report goes to DIR (default out/studies/S<N>)
  gui [--port N] [--library DIR] [--open]
                                  the design GUI in the browser (docs/GUI.md)
  gui-spec [-o DIR]               regenerate gui-spec/forms from the templates
  --help, --version
]]

local function say(...) io.stdout:write(...) end
local function err(...) io.stderr:write("nanostage: ", ...) io.stderr:write("\n") end

-- splits argv into positional arguments and options (-o X, --name X)
local function parse(argv, first, flags)
  local pos, opt = {}, {}
  local i = first
  while i <= #argv do
    local a = argv[i]
    local name = a:match "^%-%-([%w_-]+)$" or (a == "-o" and "output") or nil
    if name and flags[name] then
      if argv[i + 1] == nil then error(("option %s needs a value"):format(a), 0) end
      opt[name] = argv[i + 1]
      i = i + 2
    elseif name and a:sub(1, 1) == "-" and flags.rest then
      pos[#pos + 1] = a
      i = i + 1
    else
      pos[#pos + 1] = a
      i = i + 1
    end
  end
  return pos, opt
end

local commands = {}

function commands.run(argv)
  local ns = require "nanostage"
  local script = argv[2]
  if not script then error("run: which script? (nanostage run SCRIPT)", 0) end
  local rest, i = {}, 3
  while i <= #argv do
    if argv[i] == "-o" and argv[i + 1] then ns.options.output = argv[i + 1]; i = i + 2
    else rest[#rest + 1] = argv[i]; i = i + 1 end
  end
  local chunk, msg = loadfile(script, "t")
  if not chunk then error(msg, 0) end
  _G.arg = rest
  rest[0] = script
  chunk(table.unpack(rest))
  return 0
end

-- loads a stage name or a dump into a run
local function simulate_target(target, opt)
  local ns = require "nanostage"
  local run = require "nanostage.run"
  if target:match "%.json$" then
    local f, e = io.open(target, "r")
    if not f then error(e, 0) end
    local desc, derr = ns.json.decode(f:read "a")
    f:close()
    if not desc then error(("%s: not a model dump: %s"):format(target, derr), 0) end
    if opt.integrator then desc.settings = desc.settings or {}; desc.settings.integrator = opt.integrator end
    return run.from_model(ns.core.model(desc), desc.stage or target, desc.template)
  end
  return ns.stage(target):simulate { integrator = opt.integrator }
end

function commands.simulate(argv)
  local pos, opt = parse(argv, 2, { output = true, integrator = true })
  if not pos[1] then error("simulate: which stage? (nanostage simulate STAGE [-o DIR])", 0) end
  local r = simulate_target(pos[1], opt)
  local dir = opt.output or ("out/" .. (pos[1]:match "([^/]-)%.json$" or pos[1]))
  r:write(dir)
  say(r:table(), "\n")
  say(r:stats_line(), "; wrote ", dir, "/\n")
  return 0
end

function commands.dump(argv)
  local ns = require "nanostage"
  local pos, opt = parse(argv, 2, { output = true })
  if not pos[1] then error("dump: which stage? (nanostage dump STAGE [-o FILE])", 0) end
  local stage = ns.stage(pos[1])
  local desc = stage:description()
  desc.realised = stage:compile():generators()
  local text = ns.json.encode(desc, true) .. "\n"
  if opt.output then
    local ok, e = ns.core.fs_write_atomic(opt.output, text)
    if not ok then error(e, 0) end
  else
    say(text)
  end
  return 0
end

function commands.check(argv)
  local template = require "nanostage.template"
  local library = require "nanostage.library"
  local paths = table.move(argv, 2, #argv, 1, {})
  if #paths == 0 then paths = { template.root() .. "/library" } end
  template.register_kinds()
  local problems, valid = library.check(paths)
  -- a valid stage must also build: the same model the run compiles (bodies,
  -- pads at their design gaps, sensors, trajectory), without integrating
  for _, p in ipairs(paths) do
    if require("nanostage.core").fs_isdir(p) then library.add_path(p) end
  end
  require("nanostage.stage").check_builds(valid, problems)
  for _, p in ipairs(problems) do io.stderr:write(p, "\n") end
  if #problems > 0 then
    err(("%d problem%s"):format(#problems, #problems == 1 and "" or "s"))
    return 1
  end
  say("ok: ", table.concat(paths, " "), "\n")
  return 0
end

function commands.describe(argv)
  local template = require "nanostage.template"
  local schema = require "nanostage.schema"
  if not argv[2] then error("describe: which template? (nanostage describe TEMPLATE)", 0) end
  local t = template.load(argv[2])
  say(t.name, ": ", t.doc, "\n  (", t.file, ")\n\n")
  for _, r in ipairs(schema.describe(t.params)) do
    local def = r.default
    if type(def) == "table" then
      local parts = {}
      for _, v in ipairs(def) do parts[#parts + 1] = tostring(v) end
      def = next(def) and ("[" .. table.concat(parts, ", ") .. "]") or nil
    end
    say(("  %-28s %-14s %-22s %s\n"):format(r.path, r.type .. (r.unit and (" [" .. r.unit .. "]") or ""),
      def ~= nil and tostring(def) or (r.required and "(required)" or ""), r.doc or ""))
  end
  return 0
end

function commands.modes(argv)
  return require("nanostage.modes").main(table.move(argv, 2, #argv, 1, {}))
end

function commands.list(argv)
  local template = require "nanostage.template"
  local library = require "nanostage.library"
  if argv[2] == "templates" then
    for _, n in ipairs(template.list()) do say(n, "\n") end
    return 0
  end
  local idx = library.index()
  local kinds = {}
  for k in pairs(idx) do if not argv[2] or argv[2] == k then kinds[#kinds + 1] = k end end
  table.sort(kinds)
  for _, k in ipairs(kinds) do
    local names = {}
    for n in pairs(idx[k]) do names[#names + 1] = n end
    table.sort(names)
    say(k, ": ", table.concat(names, ", "), "\n")
  end
  return 0
end

function commands.study(argv)
  local study = require "nanostage.study"
  local which, opt, i = nil, { quick = false }, 2
  while i <= #argv do
    local a = argv[i]
    if a == "--quick" then opt.quick = true; i = i + 1
    elseif (a == "-o" or a == "--workers") and argv[i + 1] then
      opt[a == "-o" and "output" or "workers"] = argv[i + 1]; i = i + 2
    elseif not which and a:sub(1, 1) ~= "-" then which = a; i = i + 1
    else error(("study: unexpected argument '%s' (nanostage study S<N>|all [--quick] [-o DIR])"):format(a), 0) end
  end
  local all = study.find()
  if not which then
    local ids = {}
    for _, s in ipairs(all) do ids[#ids + 1] = s.id end
    error("study: which study? (nanostage study S<N>|all; bundled: " .. table.concat(ids, ", ") .. ")", 0)
  end
  local workers = opt.workers and tonumber(opt.workers)
  if opt.workers and not (workers and workers >= 0 and workers % 1 == 0) then
    error(("study: --workers expects a whole number, got '%s'"):format(opt.workers), 0)
  end
  local chosen = {}
  for _, s in ipairs(all) do
    if which == "all" or s.id:lower() == which:lower() then chosen[#chosen + 1] = s end
  end
  if #chosen == 0 then error(("study: no study '%s' in examples/studies"):format(which), 0) end
  local t0 = require("nanostage.core").proc_clock()
  for _, s in ipairs(chosen) do
    local out = opt.output
    if out and #chosen > 1 then out = out .. "/" .. s.id end
    study.options = { quick = opt.quick, output = out or ("out/studies/" .. s.id), workers = workers }
    require("nanostage").options.output = study.options.output -- for scripts that use ns.output()
    local chunk, msg = loadfile(s.file, "t")
    if not chunk then error(msg, 0) end
    chunk()
  end
  study.options = nil
  if #chosen > 1 then say(("%d studies in %.1f s\n"):format(#chosen, require("nanostage.core").proc_clock() - t0)) end
  return 0
end

function commands.gui(argv)
  return require("nanostage.gui").main(table.move(argv, 2, #argv, 1, {}))
end

commands["gui-spec"] = function(argv)
  local _, opt = parse(argv, 2, { output = true })
  for _, f in ipairs(require("nanostage.guispec").write(opt.output)) do say("wrote ", f, "\n") end
  return 0
end

-- main(argv) -> exit status; every error is one message on stderr
function M.main(argv)
  local cmd = argv[1]
  if cmd == nil or cmd == "--help" or cmd == "-h" or cmd == "help" then
    say(USAGE)
    return cmd == nil and 2 or 0
  end
  if cmd == "--version" then
    local v = require("nanostage.core").versions()
    say(("nanostage %s (Lua %s, SUNDIALS %s, libyaml %s)\n"):format(v.nanostage, v.lua, v.sundials, v.libyaml))
    return 0
  end
  local fn = commands[cmd]
  if not fn then
    err(("unknown command '%s' (see nanostage --help)"):format(cmd))
    return 2
  end
  local ok, res = xpcall(fn, function(e)
    if type(e) == "string" and (cmd ~= "run" or os.getenv "NANOSTAGE_NO_TRACEBACK") then return e end
    return debug.traceback(tostring(e), 2)
  end, argv)
  if not ok then
    err(tostring(res))
    return 1
  end
  return res or 0
end

M.commands = commands
return M
