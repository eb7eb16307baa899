-- The nanostage command line. Each command is one entry of the command table
-- below: its arguments, options (with defaults), description, example and the
-- function that runs it. `nanostage --help`, `nanostage COMMAND --help` and the
-- man page nanostage(1) (`nanostage help --man`, built and installed by CMake)
-- are all printed from this table. A new command is one `command{...}` entry.
local M = {}

local function say(...) io.stdout:write(...) end
local function err(...) io.stderr:write("nanostage: ", ...) io.stderr:write("\n") end

-- the options of the host (lua/main.c parses them, before COMMAND)
local HOST_OPTIONS = {
  { "--max-memory", arg = "SIZE", default = "4G; env NANOSTAGE_MAX_MEMORY",
    doc = "cap on the Lua heap, e.g. 512M, 4G" },
  { "--timeout", arg = "SECONDS", default = "none; env NANOSTAGE_TIMEOUT",
    doc = "stop the script after this wall time" },
  { "--traceback", doc = "show the Lua stack trace of an error (hidden by default)" },
}

local ENVIRONMENT = {
  { "NANOSTAGE_ROOT", "the installation prefix (holding bin/, share/lua/5.4/nanostage/, share/nanostage/); "
    .. "default: the directory above the executable's" },
  { "NANOSTAGE_PATH", "user library directories, separated by ':' (docs/LIBRARY.md)" },
  { "NANOSTAGE_MAX_MEMORY", "as --max-memory" },
  { "NANOSTAGE_TIMEOUT", "as --timeout" },
  { "LUA_PATH, LUA_CPATH", "extra Lua module directories for design scripts (absolute entries only; "
    .. "the working directory is never searched)" },
}

local commands, order = {}, {}

-- command{name, args = {{NAME, doc}...}, options = {{"-o", "--output", arg =
-- "DIR", default = ..., doc = ...}...}, summary, doc, example, run =
-- function(pos, opt, argv) -> status}. args[i].many: one or more; .optional.
-- rest: the words after the first argument go to run unparsed (a script's
-- arguments), except the options listed.
local function command(spec)
  spec.options = spec.options or {}
  table.insert(spec.options, { "-h", "--help", doc = "this help" })
  commands[spec[1]] = spec
  order[#order + 1] = spec[1]
end

local function option_name(o) return o[2] or o[1] end

-- "-o, --output DIR"
local function option_label(o)
  return (o[2] and (o[1] .. ", " .. o[2]) or o[1]) .. (o.arg and (" " .. o.arg) or "")
end

local function synopsis(c)
  local parts = { "nanostage", c[1] }
  for _, a in ipairs(c.args or {}) do
    local s = a[1] .. (a.many and "..." or "")
    parts[#parts + 1] = a.optional and ("[" .. s .. "]") or s
  end
  for _, o in ipairs(c.options) do
    if o[1] ~= "-h" then parts[#parts + 1] = "[" .. o[1] .. (o.arg and (" " .. o.arg) or "") .. "]" end
  end
  if c.rest then parts[#parts + 1] = "[" .. c.rest .. "...]" end
  return table.concat(parts, " ")
end

-- word-wraps text to width, each line after the first indented by indent
local function wrap(text, width, indent)
  local lines, line = {}, ""
  for word in text:gmatch "%S+" do
    if #line > 0 and #line + 1 + #word > width then
      lines[#lines + 1] = line
      line = word
    else
      line = #line > 0 and (line .. " " .. word) or word
    end
  end
  lines[#lines + 1] = line
  return table.concat(lines, "\n" .. (" "):rep(indent))
end

local function rows(list, label, doc)
  local out = {}
  for _, r in ipairs(list) do
    local l = label(r)
    local d = doc(r)
    if #l > 22 then
      out[#out + 1] = "  " .. l .. "\n" .. (" "):rep(26) .. wrap(d, 52, 26)
    else
      out[#out + 1] = ("  %-22s  %s"):format(l, wrap(d, 52, 26))
    end
  end
  return table.concat(out, "\n")
end

local function option_doc(o)
  return o.doc .. (o.default and (" (default: " .. o.default .. ")") or "")
end

-- the text of `nanostage COMMAND --help`
function M.help(name)
  local c = assert(commands[name], name)
  local t = { "usage: " .. synopsis(c), "", wrap(c.doc or c.summary, 78, 0), "" }
  if c.args and #c.args > 0 then
    t[#t + 1] = "arguments:"
    t[#t + 1] = rows(c.args, function(a) return a[1] end, function(a) return a[2] end)
    t[#t + 1] = ""
  end
  t[#t + 1] = "options:"
  t[#t + 1] = rows(c.options, option_label, option_doc)
  t[#t + 1] = ""
  t[#t + 1] = "example:"
  t[#t + 1] = "  " .. c.example
  return table.concat(t, "\n") .. "\n"
end

-- the text of `nanostage --help`
function M.usage()
  local t = { "usage: nanostage [HOST OPTIONS] COMMAND [ARGS]", "", "commands:" }
  t[#t + 1] = rows(order, function(n) return n end, function(n) return commands[n].summary end)
  t[#t + 1] = ""
  t[#t + 1] = "host options (before COMMAND):"
  t[#t + 1] = rows(HOST_OPTIONS, option_label, option_doc)
  t[#t + 1] = ""
  t[#t + 1] = "`nanostage COMMAND --help` for a command's arguments and options; `man nanostage`."
  return table.concat(t, "\n") .. "\n"
end

-- roff escapes: backslashes, hyphens, a leading dot or quote
local function roff(s)
  s = s:gsub("\\", "\\e"):gsub("%-", "\\-")
  return (s:gsub("^([.'])", "\\&%1"))
end

-- the man page nanostage(1), in roff
function M.man()
  local v = require("nanostage.core").version
  local t = { ('.TH NANOSTAGE 1 "" "nanostage %s" "User Commands"'):format(v), ".SH NAME",
    "nanostage \\- dynamic accuracy design of nano\\-precision positioning stages", ".SH SYNOPSIS",
    ".B nanostage", "[\\fIHOST OPTIONS\\fR] \\fICOMMAND\\fR [\\fIARGS\\fR]", ".SH DESCRIPTION",
    roff("Simulates positioning stages (multi-rigid-body dynamics with nonlinear aerostatic-bearing springs) "
      .. "built from parameterized templates and a YAML component library, from the command line or from "
      .. "Lua design scripts (require \"nanostage\"; the Lua API is in docs/API.md)."),
    ".SH COMMANDS" }
  for _, n in ipairs(order) do
    local c = commands[n]
    t[#t + 1] = ".SS " .. roff(synopsis(c))
    t[#t + 1] = roff(c.doc or c.summary)
    for _, a in ipairs(c.args or {}) do
      t[#t + 1] = ".TP\n.I " .. roff(a[1]) .. "\n" .. roff(a[2])
    end
    for _, o in ipairs(c.options) do
      t[#t + 1] = ".TP\n.B " .. roff(option_label(o)) .. "\n" .. roff(option_doc(o))
    end
    t[#t + 1] = ".PP\nExample:\n.EX\n" .. roff(c.example) .. "\n.EE"
  end
  t[#t + 1] = ".SH HOST OPTIONS"
  for _, o in ipairs(HOST_OPTIONS) do t[#t + 1] = ".TP\n.B " .. roff(option_label(o)) .. "\n" .. roff(option_doc(o)) end
  t[#t + 1] = ".SH ENVIRONMENT"
  for _, e in ipairs(ENVIRONMENT) do t[#t + 1] = ".TP\n.B " .. roff(e[1]) .. "\n" .. roff(e[2]) end
  t[#t + 1] = ".SH EXIT STATUS\n0 on success, 1 on an error (one message on stderr), 2 on a usage error, "
    .. "130 after Ctrl\\-C."
  t[#t + 1] = ".SH FILES\n.TP\n.I PREFIX/share/nanostage\nthe bundled templates, library and studies\n"
    .. ".TP\n.I PREFIX/share/doc/nanostage\nthe documentation (README.md, TUTORIAL.md, API.md, LIBRARY.md, ...)"
  return table.concat(t, "\n") .. "\n"
end

-- a usage error: the message and the pointer to --help, status 2
local function usage_error(name, msg)
  error({ usage = ("%s: %s (see nanostage %s --help)"):format(name, msg, name) })
end

-- parses argv[first..] for command c -> positional arguments, options; nil
-- if --help was asked for
local function parse(c, argv, first)
  local by, valid = {}, {}
  for _, o in ipairs(c.options) do
    by[o[1]] = o
    if o[2] then by[o[2]] = o end
    valid[#valid + 1] = option_label(o)
  end
  local pos, opt, i = {}, {}, first
  while i <= #argv do
    local a = argv[i]
    local o = by[a]
    if c.rest and #pos >= 1 and not (o and o.keep) then
      pos[#pos + 1] = a
      i = i + 1
    elseif o and a ~= "-h" and a ~= "--help" then
      local key = option_name(o):gsub("^%-+", "")
      if o.arg then
        if argv[i + 1] == nil then usage_error(c[1], ("option %s needs a value (%s)"):format(a, o.arg)) end
        opt[key] = argv[i + 1]
        i = i + 2
      else
        opt[key] = true
        i = i + 1
      end
    elseif o then
      return nil
    elseif a:match "^%-." and not tonumber(a) then
      usage_error(c[1], ("unknown option '%s' (valid: %s)"):format(a, table.concat(valid, ", ")))
    else
      pos[#pos + 1] = a
      i = i + 1
    end
  end
  local args = c.args or {}
  local nmin, nmax = 0, 0
  for _, a in ipairs(args) do
    if not a.optional then nmin = nmin + 1 end
    nmax = a.many and math.huge or nmax + 1
  end
  if c.rest then nmax = math.huge end
  if #pos < nmin then usage_error(c[1], ("which %s? (%s)"):format(args[#pos + 1][1], synopsis(c))) end
  if #pos > nmax then usage_error(c[1], ("unexpected argument '%s' (%s)"):format(pos[nmax + 1], synopsis(c))) end
  return pos, opt
end

-- ---- the commands -----------------------------------------------------------

command {
  "run", summary = "run a Lua design script",
  doc = "Runs a Lua design script with the nanostage package loaded (local ns = require \"nanostage\"). "
    .. "The words after SCRIPT are the script's arguments (arg[1], ...; arg[0] is SCRIPT), except -o DIR, "
    .. "which ns.output() returns. Under `mpirun -n N`, the script's sweeps run their cases on the N-1 "
    .. "worker ranks (docs/CLUSTER.md).",
  args = { { "SCRIPT", "the Lua script (text; precompiled chunks are refused)" } },
  rest = "ARGS",
  options = { { "-o", "--output", arg = "DIR", keep = true, default = "the script's own choice",
                doc = "the output directory a script asks for with ns.output(default)" } },
  example = "nanostage run examples/htype_baseline.lua -o out/htype_baseline",
  run = function(pos, opt)
    local ns = require "nanostage"
    if opt.output then ns.options.output = opt.output end
    local script = pos[1]
    local chunk, msg = loadfile(script, "t")
    if not chunk then error(msg, 0) end
    local rest = table.move(pos, 2, #pos, 1, {})
    rest[0] = script
    _G.arg = rest
    M.script = script
    chunk(table.unpack(rest))
    return 0
  end,
}

-- loads a stage name or a dump into a run (stream: its result directory, a streamed run)
local function simulate_target(target, opt, stream)
  local ns = require "nanostage"
  local run = require "nanostage.run"
  if target:match "%.json$" then
    local f, e = io.open(target, "r")
    if not f then error(e, 0) end
    local desc, derr = ns.json.decode(f:read "a")
    f:close()
    if not desc then error(("%s: not a model dump: %s"):format(target, derr), 0) end
    if opt.integrator then desc.settings = desc.settings or {}; desc.settings.integrator = opt.integrator end
    return run.from_model(ns.core.model(desc), desc.stage or target, desc.template, nil, { stream = stream })
  end
  return ns.stage(target):simulate { integrator = opt.integrator, stream = stream }
end

command {
  "simulate", summary = "simulate a library stage (or a model dump) on its default trajectory",
  doc = "Simulates a stage instance of the library (or a model dump written by `nanostage dump`) on its "
    .. "default trajectory; writes DIR/timeseries.csv and DIR/summary.json and prints the phase table "
    .. "of the motion and measurement errors.",
  args = { { "STAGE|DUMP.json", "a stage of the library (nanostage list stage) or a model dump" } },
  options = {
    { "-o", "--output", arg = "DIR", default = "out/STAGE", doc = "the result directory" },
    { "--integrator", arg = "NAME", default = "the stage's solver.integrator",
      doc = "auto, adams, bdf, bdf_dense, bdf_klu, erk or erk8" },
    { "--stream", doc = "write timeseries.csv as the samples are produced and accumulate the metrics on the fly: "
      .. "memory stays bounded whatever the run's length (the same files; the metrics agree with the default's "
      .. "to round-off, docs/PERFORMANCE.md)" },
  },
  example = "nanostage simulate htype_reference -o out/htype_reference",
  run = function(pos, opt)
    local dir = opt.output or ("out/" .. (pos[1]:match "([^/]-)%.json$" or pos[1]))
    local r = simulate_target(pos[1], opt, opt.stream and dir or nil)
    if not opt.stream then r:write(dir) end
    say(r:table(), "\n")
    say(r:stats_line(), "; wrote ", dir, "/\n")
    return 0
  end,
}

command {
  "dump", summary = "the compiled model of a stage as JSON",
  doc = "Prints (or writes) the compiled model of a stage as JSON (docs/DUMP.md): bodies, elements, "
    .. "settings and the realised trajectory and generators; `nanostage simulate FILE.json` runs it.",
  args = { { "STAGE", "a stage of the library (nanostage list stage)" } },
  options = { { "-o", "--output", arg = "FILE", default = "standard output", doc = "the JSON file" } },
  example = "nanostage dump htype_reference -o htype_reference.json",
  run = function(pos, opt)
    local ns = require "nanostage"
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
  end,
}

command {
  "check", summary = "validate library YAML files or directories",
  doc = "Validates library YAML files (or every file under directories) against their kinds' schemas; "
    .. "each problem is one line with file:line:col.",
  args = { { "PATH", "a YAML file or a library directory (default: the bundled library)", many = true,
             optional = true } },
  example = "nanostage check mylib/",
  run = function(pos)
    local template = require "nanostage.template"
    local library = require "nanostage.library"
    local paths = #pos > 0 and pos or { library.root() .. "/library" }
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
  end,
}

-- prints the parameters of a schema: path, type [unit], value or default, doc
local function describe_rows(rows, value_of)
  for _, r in ipairs(rows) do
    local def = value_of and value_of(r.path)
    if def == nil then def = r.default end
    if r.type == "table" then def = nil end
    if type(def) == "table" then
      local parts = {}
      for _, v in ipairs(def) do parts[#parts + 1] = tostring(v) end
      def = next(def) and ("[" .. table.concat(parts, ", ") .. "]") or nil
    end
    say(("  %-28s %-14s %-22s %s\n"):format(r.path, r.type .. (r.unit and (" [" .. r.unit .. "]") or ""),
      def ~= nil and tostring(def) or (r.required and "(required)" or ""), r.doc or ""))
  end
end

-- the load curve of a bearing: load and stiffness across its valid range,
-- and its stiffest point there
local function describe_bearing(pad)
  local bearings = require "nanostage.bearings"
  local load = require("nanostage.components").template("bearing").load(pad)
  local lo, hi = table.unpack(pad.valid or { 3e-6, 15e-6 })
  say(("\n  load curve (%s model, %s %.4g-%.4g um):\n"):format(pad.model, pad.valid and "valid" or "shown",
    lo * 1e6, hi * 1e6))
  say(("  %10s %12s %16s\n"):format("gap [um]", "load [N]", "stiffness [N/um]"))
  for i = 0, 4 do
    local h = lo + (hi - lo) * i / 4
    local F, k = bearings.eval(load, h)
    say(("  %10.4g %12.4g %16.4g\n"):format(h * 1e6, F, k * 1e-6))
  end
  local h, k = bearings.peak_stiffness(load, lo, hi)
  local F = bearings.eval(load, h)
  say(("  stiffest point: %.4g um, %.4g N, %.4g N/um\n"):format(h * 1e6, F, k * 1e-6))
end

-- a library component: its file, source, every parameter with its value
-- (as written, or the default), and a bearing's load curve
local function describe_component(kind, name)
  local library = require "nanostage.library"
  local schema = require "nanostage.schema"
  local raw, where = library.get(kind, name)
  local value = library.load(kind, name)
  local src = raw.source or raw.sources or ""
  if type(src) == "table" then
    local parts = {}
    for _, v in ipairs(src) do parts[#parts + 1] = tostring(v) end
    src = table.concat(parts, "; ")
  end
  say(("%s %s: %s\n  (%s)\n\n"):format(kind, name, src, (where(raw, "kind"))))
  local function raw_at(path)
    local v = raw
    for k in path:gmatch "[^.]+" do
      if type(v) ~= "table" then return nil end
      v = v[k]
    end
    return v
  end
  local rows = {} -- the parameters of sub-tables the component does not have are left out
  for _, r in ipairs(schema.describe(assert(library.schema(kind, raw)))) do
    local parent = r.path:match "^(.*)%.[^.]+$"
    if (not parent or raw_at(parent) ~= nil) and (r.type ~= "table" or raw_at(r.path) ~= nil) then
      rows[#rows + 1] = r
    end
  end
  describe_rows(rows, raw_at)
  if kind == "bearing" then describe_bearing(value) end
end

command {
  "describe", summary = "the parameters of a template or a library component",
  doc = "Lists the parameters of a template (nanostage list templates): path, type and unit, default, "
    .. "and what it means; or of a library component (nanostage list): its file and source, every "
    .. "parameter with its value, and for a bearing its load curve over the valid range and its "
    .. "stiffest point. A misspelt name gets a suggestion.",
  args = { { "NAME", "a template name (htype, aerostatic, ...) or a component name (orifice_40mm_5bar, ...)" } },
  example = "nanostage describe orifice_40mm_5bar",
  run = function(pos)
    local template = require "nanostage.template"
    local library = require "nanostage.library"
    local schema = require "nanostage.schema"
    local name, names = pos[1], template.list()
    for _, n in ipairs(names) do
      if n == name then
        local t = template.load(name)
        say(t.name, ": ", t.doc, "\n  (", t.file, ")\n\n")
        describe_rows(schema.describe(t.params))
        return 0
      end
    end
    local idx = library.index()
    local kinds = {}
    for k, entries in pairs(idx) do
      if entries[name] then kinds[#kinds + 1] = k end
      for n in pairs(entries) do names[#names + 1] = n end
    end
    table.sort(kinds)
    for i, k in ipairs(kinds) do
      if i > 1 then say "\n" end
      describe_component(k, name)
    end
    if #kinds > 0 then return 0 end
    local s = schema.suggest(name, names)
    error(("describe: no template or library component '%s'%s"):format(name,
      s and (" (did you mean '%s'?)"):format(s) or " (nanostage list; nanostage list templates)"), 0)
  end,
}

command {
  "bearing", summary = "fit a bearing's measured load-gap points and write its library YAML",
  doc = "`bearing fit POINTS.csv --name NAME`: the least-squares Richards fit (GSL Levenberg-Marquardt) "
    .. "of measured load-gap points, written as the YAML of a library bearing (with the fit's residuals as "
    .. "a comment), or with --model table the points themselves; `nanostage check` accepts the file as it is.",
  args = { { "fit", "the action" }, { "POINTS.csv", "a CSV with the header gap_um,load_N (or gap_mm, gap_m)" } },
  options = {
    { "--name", arg = "NAME", default = "required", doc = "the component's name" },
    { "--model", arg = "MODEL", default = "richards", doc = "richards (the fit) or table (the points)" },
    { "--source", arg = "TEXT", default = "the CSV's file name", doc = "where the points come from" },
    { "-o", "--output", arg = "FILE", default = "standard output", doc = "the YAML file" },
  },
  example = "nanostage bearing fit pad.csv --name my_pad -o mylib/bearings/my_pad.yaml",
  run = function(pos, opt)
    if pos[1] ~= "fit" then usage_error("bearing", ("unknown action '%s' (actions: fit)"):format(pos[1])) end
    if not opt.name then usage_error("bearing", "which name? (--name NAME)") end
    local bearings = require "nanostage.bearings"
    local ok, h, F = pcall(bearings.read_csv, pos[2])
    if not ok then error(h, 0) end
    local text = bearings.yaml(opt.name, h, F, { model = opt.model, source = opt.source or pos[2] })
    if opt.output then
      local done, e = require("nanostage.core").fs_write_atomic(opt.output, text)
      if not done then error(e, 0) end
      say(("wrote %s\n"):format(opt.output))
    else
      say(text)
    end
    return 0
  end,
}

command {
  "modes", summary = "natural frequencies, mode shapes and frequency responses of a stage",
  doc = "The modes of a library stage at its static equilibrium (open loop): a mode table on the "
    .. "terminal, and DIR/modes.csv, DIR/modes.json and, per actuator, DIR/frf_<actuator>.csv and "
    .. "DIR/bode_<actuator>.svg and .png (docs/LINEAR_ANALYSIS.md).",
  args = { { "STAGE", "a stage of the library (nanostage list stage)" } },
  options = {
    { "-o", "--output", arg = "DIR", default = "out/STAGE-modes", doc = "the result directory" },
    { "-n", arg = "N", default = "all", doc = "modes shown in the table" },
    { "--fmin", arg = "HZ", default = "1", doc = "lowest frequency of the responses" },
    { "--fmax", arg = "HZ", default = "5000", doc = "highest frequency of the responses" },
    { "--no-frf", doc = "no frequency responses" },
  },
  example = "nanostage modes htype_reference -n 6",
  run = function(pos, opt) return require("nanostage.modes").command(pos[1], opt) end,
}

command {
  "sensitivity", summary = "gradients of a stage's smooth metrics by CVODES forward sensitivities",
  doc = "One run of a library stage with CVODES forward sensitivities (docs/SENSITIVITY.md): the gradient of "
    .. "every error signal's smooth metrics (mean, std and rms of Sca, Scw, St, PE) with respect to each "
    .. "parameter, at the stage's design (or the one --set gives). A parameter is a schema path, as stage:set "
    .. "takes it (drive.x.dz), or a model field KIND:OBJECT[COMP] (body.mass:slider, pad.c:AB_bs_h_*). Prints "
    .. "the table (PE mean, PE std and the rms per phase, in nm or nrad per mm of an offset) and writes "
    .. "DIR/sensitivity.json and DIR/sensitivity.csv (SI per SI). Needs a CVODES integrator: auto runs "
    .. "bdf_dense; erk, erk8 and a sampled servo are refused.",
  args = { { "STAGE", "a stage of the library (nanostage list stage)" } },
  options = {
    { "--params", arg = "P1,P2,...", default = "required", doc = "the parameters, comma-separated" },
    { "--set", arg = "PATH=VALUE,...", default = "the stage's values", doc = "the design point (stage:set values)" },
    { "--integrator", arg = "NAME", default = "bdf_dense (auto) or the stage's", doc = "bdf, bdf_dense, bdf_klu or adams" },
    { "--tol-scale", arg = "X", default = "1", doc = "multiplies every solver tolerance" },
    { "--error-control", doc = "the sensitivities in CVODES' error test: needed at a symmetric design, where "
      .. "the state's steps do not resolve them (docs/SENSITIVITY.md); costly where a sensitivity is zero by "
      .. "symmetry" },
    { "-o", "--output", arg = "DIR", default = "out/STAGE-sensitivity", doc = "the result directory" },
  },
  example = "nanostage sensitivity htype_reference --params drive.x.dz,drive.y.dx --set drive.x.dz=10mm",
  run = function(pos, opt)
    local ns = require "nanostage"
    local sens = require "nanostage.sensitivity"
    if not opt.params then usage_error("sensitivity", "which parameters? (--params P1,P2,...)") end
    local stage = ns.stage(pos[1])
    for item in (opt.set or ""):gmatch "[^,]+" do
      local path, value = item:match "^%s*([^=]-)%s*=%s*(.-)%s*$"
      if not path then usage_error("sensitivity", ("--set expects PATH=VALUE, got '%s'"):format(item)) end
      stage:set(path, tonumber(value) or value)
    end
    local params = {}
    for p in opt.params:gmatch "[^,]+" do params[#params + 1] = p:match "^%s*(.-)%s*$" end
    local integ = opt.integrator
    if not integ and stage:get "solver.integrator" == "auto" then integ = "bdf_dense" end
    local tol = opt["tol-scale"] and tonumber(opt["tol-scale"])
    if opt["tol-scale"] and not tol then usage_error("sensitivity", "--tol-scale expects a number") end
    local result = sens.analyze(stage, params,
      { integrator = integ, tol_scale = tol, error_control = opt["error-control"] and true or nil })
    local dir = opt.output or ("out/" .. pos[1] .. "-sensitivity")
    sens.write(result, stage, dir)
    say(sens.table(result, stage), "\n")
    say(result.run:stats_line(), "; wrote ", dir, "/\n")
    return 0
  end,
}

command {
  "list", summary = "the library's components (or the templates)",
  doc = "Lists the library's components by kind (bundled, NANOSTAGE_PATH and user directories), or the "
    .. "template names with `list templates`.",
  args = { { "KIND", "one kind (bearing, stage, trajectory, ...) or `templates`", optional = true } },
  example = "nanostage list bearing",
  run = function(pos)
    local template = require "nanostage.template"
    local library = require "nanostage.library"
    if pos[1] == "templates" then
      for _, n in ipairs(template.list()) do say(n, "\n") end
      return 0
    end
    local idx = library.index()
    local kinds = {}
    for k in pairs(idx) do if not pos[1] or pos[1] == k then kinds[#kinds + 1] = k end end
    table.sort(kinds)
    for _, k in ipairs(kinds) do
      local names = {}
      for n in pairs(idx[k]) do names[#names + 1] = n end
      table.sort(names)
      say(k, ": ", table.concat(names, ", "), "\n")
    end
    return 0
  end,
}

command {
  "study", summary = "run a bundled study (S0-S6) and write its report",
  doc = "Runs a bundled study of examples/studies/ (or all of them); each writes DIR/report.md with "
    .. "figures, trend tables beside the paper's, and data (docs/STUDIES_GUIDE.md). Under `mpirun -n N` the "
    .. "sweeps' cases run on the N-1 worker ranks and the files are those of a plain run (docs/CLUSTER.md).",
  args = { { "S<N>|all", "a study id (S0 ... S6) or all" } },
  options = {
    { "--quick", doc = "coarser sweeps and shorter runs (a smoke test, not the paper's numbers)" },
    { "-o", "--output", arg = "DIR", default = "out/studies/S<N>", doc = "the report directory" },
    { "--workers", arg = "N", default = "the number of processors", doc = "parallel sweep workers (0: none)" },
    { "--hdf5", doc = "also write each sweep's case table and time series as one HDF5 file beside its CSV "
                      .. "(sweeps/all.h5; docs/RESULTS.md)" },
  },
  example = "nanostage study S0 -o out/s0",
  run = function(pos, opt)
    local study = require "nanostage.study"
    local which = pos[1]
    local all = study.find()
    local workers = opt.workers and tonumber(opt.workers)
    if opt.workers and not (workers and workers >= 0 and workers % 1 == 0) then
      error(("study: --workers expects a whole number, got '%s'"):format(opt.workers), 0)
    end
    local chosen = {}
    for _, s in ipairs(all) do
      if which == "all" or s.id:lower() == which:lower() then chosen[#chosen + 1] = s end
    end
    if #chosen == 0 then
      local ids = {}
      for _, s in ipairs(all) do ids[#ids + 1] = s.id end
      error(("study: no study '%s' (bundled: %s, all)"):format(which, table.concat(ids, ", ")), 0)
    end
    local t0 = require("nanostage.core").proc_clock()
    for _, s in ipairs(chosen) do
      local out = opt.output
      if out and #chosen > 1 then out = out .. "/" .. s.id end
      study.options = { quick = opt.quick or false, output = out or ("out/studies/" .. s.id), workers = workers,
                        hdf5 = opt.hdf5 and "series" or nil }
      require("nanostage").options.output = study.options.output -- for scripts that use ns.output()
      local chunk, msg = loadfile(s.file, "t")
      if not chunk then error(msg, 0) end
      chunk()
    end
    study.options = nil
    if #chosen > 1 then say(("%d studies in %.1f s\n"):format(#chosen, require("nanostage.core").proc_clock() - t0)) end
    return 0
  end,
}

command {
  "mc", summary = "tolerance Monte Carlo: the yield of a stage and its contributors",
  doc = "Samples the tolerances of a `kind: tolerances` file (or library component) up front, runs every sample "
    .. "through the sweep workers (resumable), and writes DIR/report.md with the yield of each specification "
    .. "(Wilson 95 % interval), each metric's distribution (histograms), the contributors ranked by SRC and "
    .. "first-order/total Sobol' indices with bootstrap intervals, the linearized (first-order) yield from "
    .. "the gradients at the nominal design beside the sampled one, samples.csv and summary.json "
    .. "(docs/MONTE_CARLO.md). The same seed and N give the same samples.csv and summary.json with any --workers.",
  args = { { "TOLERANCES", "a tolerances YAML file, or a library name (nanostage list tolerances)" } },
  options = {
    { "-n", arg = "N", default = "the file's sampling.n", doc = "base samples (Saltelli: N (k + 2) runs for k factors)" },
    { "--seed", arg = "S", default = "the file's sampling.seed", doc = "MT19937 seed of random and lhs and of the bootstrap" },
    { "--method", arg = "M", default = "the file's sampling.method", doc = "random, lhs or sobol" },
    { "--no-indices", doc = "no Saltelli design: N runs, yield and SRC only" },
    { "--bootstrap", arg = "B", default = "the file's sampling.bootstrap", doc = "bootstrap resamples (0: no intervals)" },
    { "-o", "--output", arg = "DIR", default = "out/mc-NAME", doc = "the report directory" },
    { "--workers", arg = "W", default = "the number of processors", doc = "parallel run workers (0: none)" },
    { "--hdf5", doc = "also write the runs' case table as one HDF5 file (DIR/runs/*.h5; docs/RESULTS.md)" },
    { "--no-linearized", doc = "no linearized (first-order) yield: it costs one CVODES sensitivity run with every "
      .. "parameter the kernel can move (about one plain run per parameter; docs/PERFORMANCE.md) and two runs per "
      .. "other parameter" },
  },
  example = "nanostage mc s5_packaging_tolerances -n 16 --method sobol -o out/mc_s5",
  run = function(pos, opt)
    local function whole(name, s, lo)
      local x = s and math.tointeger(tonumber(s))
      if s and not (x and x >= lo) then usage_error("mc", ("%s expects a whole number ≥ %d, got '%s'"):format(name, lo, s)) end
      return x
    end
    local mc = require "nanostage.mc"
    local name = pos[1]:match "([^/]-)%.ya?ml$" or pos[1]:match "[^/]+$"
    local r = mc.run(pos[1], { n = whole("-n", opt.n, 2), seed = whole("--seed", opt.seed, 1), method = opt.method,
      indices = opt["no-indices"] and false, bootstrap = whole("--bootstrap", opt.bootstrap, 0),
      workers = whole("--workers", opt.workers, 0), dir = opt.output or ("out/mc-" .. name), hdf5 = opt.hdf5 and true,
      linearized = not opt["no-linearized"] })
    local lin = r.linearized
    for si, y in ipairs(r.yield) do
      say(("%s: yield %.1f %% (%d of %d), 95 %% Wilson interval [%.1f %%, %.1f %%]\n"):format(y.spec, 100 * y.yield,
        y.pass, y.total, 100 * y.lo, 100 * y.hi))
      local ly = lin and lin.yield and lin.yield[si]
      if ly and ly.large then
        say(("%s: linearized yield %.1f %% on the same designs, %.1f %% of %d draws [%.1f %%, %.1f %%]\n"):format(
          y.spec, 100 * ly.same, 100 * ly.large, ly.total, 100 * ly.lo, 100 * ly.hi))
      end
    end
    if lin and (lin.why or lin.error) then say(("linearized yield not computed: %s\n"):format(lin.why or lin.error)) end
    say(("%d runs (%d failed) in %.0f s; wrote %s/report.md\n"):format(r.runs, #r.failed, r.wall_s, r.dir))
    return 0
  end,
}

command {
  "gui", summary = "the design GUI in the browser (docs/GUI.md)",
  doc = "Serves the design GUI on the loopback interface (docs/GUI.md).",
  options = {
    { "--port", arg = "N", default = "8470", doc = "the loopback port (0: any free one)" },
    { "--library", arg = "DIR", doc = "the user library directory" },
    { "--runs", arg = "DIR", default = "a fresh directory under $TMPDIR", doc = "the run directory" },
    { "--max-runs", arg = "N", default = "the number of processors", doc = "jobs run at once" },
    { "--open", doc = "open the browser" },
  },
  example = "nanostage gui --open",
  run = function(_, _, argv) return require("nanostage.gui").main(table.move(argv, 2, #argv, 1, {})) end,
}

command {
  "gui-spec", summary = "regenerate gui-spec/forms from the templates",
  doc = "Regenerates the GUI's forms (gui-spec/forms) from the templates' schemas (docs/GUI.md).",
  options = { { "-o", "--output", arg = "DIR", default = "<root>/gui-spec/forms", doc = "the forms directory" } },
  example = "nanostage gui-spec",
  run = function(_, opt)
    for _, f in ipairs(require("nanostage.guispec").write(opt.output)) do say("wrote ", f, "\n") end
    return 0
  end,
}

command {
  "env", summary = "the LUA_PATH and LUA_CPATH lines for a stock lua5.4",
  doc = "Prints shell lines that put this installation (or build tree) on a stock lua5.4's module path, "
    .. "so that `lua5.4 -e 'require \"nanostage\"'` works: eval \"$(nanostage env)\".",
  example = "eval \"$(build/nanostage env)\" && lua5.4 -e 'print(require(\"nanostage\").version)'",
  run = function()
    local i = require("nanostage.library").installation()
    local function q(s) return "'" .. s:gsub("'", "'\\''") .. "'" end
    say(("export LUA_PATH=%s\n"):format(q(i.lua .. "/?.lua;" .. i.lua .. "/?/init.lua;;")))
    say(("export LUA_CPATH=%s\n"):format(q(i.lua_c .. "/?.so;;")))
    return 0
  end,
}

command {
  "help", summary = "this list, a command's help, or the man page",
  doc = "Prints the list of commands, the help of COMMAND (as `nanostage COMMAND --help`), or with --man "
    .. "the man page nanostage(1) in roff.",
  args = { { "COMMAND", "a command", optional = true } },
  options = { { "--man", doc = "the man page, in roff (man -l -)" } },
  example = "nanostage help simulate",
  run = function(pos, opt)
    if opt.man then say(M.man()) return 0 end
    if pos[1] and not commands[pos[1]] then usage_error("help", ("unknown command '%s'"):format(pos[1])) end
    say(pos[1] and M.help(pos[1]) or M.usage())
    return 0
  end,
}

-- ---- errors -----------------------------------------------------------------

-- "file:line" of each frame of the user's own code (a script: not the
-- package, a template or C), innermost first
local function user_frames(level)
  local lib = require "nanostage.library"
  local ok, inst = pcall(lib.installation)
  local own = ok and { inst.lua .. "/", inst.root .. "/" } or {}
  local out = {}
  while true do
    local info = debug.getinfo(level, "Sl")
    if not info then return out end
    if info.source:sub(1, 1) == "@" and info.currentline > 0 then
      local file, mine = info.source:sub(2), false
      for _, d in ipairs(own) do mine = mine or file:sub(1, #d) == d end
      if not mine then out[#out + 1] = ("%s:%d"):format(info.short_src, info.currentline) end
    end
    level = level + 1
  end
end

-- msg, prefixed with the innermost user frame's file:line unless it names one
local function located(msg, level)
  local frames = user_frames(level + 1)
  for _, at in ipairs(frames) do
    if msg:find(at, 1, true) then return msg end
  end
  return frames[1] and (frames[1] .. ": " .. msg) or msg
end

-- main(argv, host) -> exit status; host.traceback (--traceback) adds the Lua
-- stack trace to an error, which is otherwise one message on stderr that
-- names the user's script file:line where the error passed through it
function M.main(argv, host)
  host = host or {}
  local cmd = argv[1]
  if cmd == nil or cmd == "--help" or cmd == "-h" then
    say(M.usage())
    return cmd == nil and 2 or 0
  end
  if cmd == "--version" then
    local v = require("nanostage.core").versions()
    say(("nanostage %s (Lua %s, SUNDIALS %s, libyaml %s)\n"):format(v.nanostage, v.lua, v.sundials, v.libyaml))
    return 0
  end
  local c = commands[cmd]
  if not c then
    err(("unknown command '%s' (commands: %s; see nanostage --help)"):format(cmd, table.concat(order, ", ")))
    return 2
  end
  -- under mpirun: MPI started, and a worker rank's outputs in its scratch directory (docs/CLUSTER.md)
  local cluster = require "nanostage.cluster"
  local okc, cerr = pcall(cluster.start)
  if not okc then
    err(tostring(cerr))
    return 1
  end
  local ok, res = xpcall(function()
    local pos, opt = parse(c, argv, 2)
    if not pos then say(M.help(cmd)) return 0 end
    if cluster.worker() then
      for _, o in ipairs(c.options or {}) do
        if o[2] == "--output" then opt.output = cluster.scratch() .. "/output" end
      end
    end
    return c.run(pos, opt, argv)
  end, function(e)
    if type(e) == "table" and (e.usage or cluster.ended(e)) then return e end
    local msg = tostring(e)
    if host.traceback then return debug.traceback(msg, 2) end
    -- protected: a pending Ctrl-C or time limit raised here keeps the message
    local okl, with = pcall(located, msg, 3)
    return okl and with or msg
  end)
  if not ok then
    if type(res) == "table" and res.usage then
      err(res.usage)
      return cluster.finish(2, cluster.worker() and res.usage)
    end
    if cluster.ended(res) then return cluster.finish(1) end
    if cluster.worker() then return cluster.finish(1, tostring(res)) end -- rank 0 reports
    err(tostring(res))
    return cluster.finish(1)
  end
  return cluster.finish(res or 0)
end

M.commands = commands
return M
