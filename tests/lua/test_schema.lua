-- Tests of nanostage.schema: conversion to SI, defaults, and every problem message with its position.
local core = require "nanostage.core"
local schema = require "nanostage.schema"

local checks, bad_cases = 0, 0
local function fail(msg) error(msg, 2) end
local function eq(got, want, what)
  checks = checks + 1
  if got ~= want then fail(("%s: expected %s, got %s"):format(what, tostring(want), tostring(got))) end
end
local function near(got, want, what)
  checks = checks + 1
  if type(got) ~= "number" or math.abs(got - want) > 1e-12 * math.abs(want) then
    fail(("%s: expected %.17g, got %s"):format(what, want, tostring(got)))
  end
end

-- the problem list has exactly one problem containing each of the given strings
local function has_problem(problems, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  local subs = { ... }
  for _, p in ipairs(problems) do
    local all = true
    for _, s in ipairs(subs) do
      if not p:find(s, 1, true) then all = false break end
    end
    if all then return p end
  end
  fail(("no problem contains %q; problems:\n%s"):format(table.concat(subs, "' and '"), table.concat(problems, "\n")))
end

local pad = {
  stiffness = { "stiffness", required = true, doc = "film stiffness at the working gap" },
  mass      = { "mass", range = { 0, 10 }, open = "lo", doc = "pad mass" },
  gap       = { "length", range = { 0, 1e-4 }, doc = "working gap" },
  supply    = { "pressure", default = "5 bar", doc = "supply pressure (gauge)" },
  area      = { "area", optional = true },
  count     = { "integer", default = 1, range = { 1, 64 } },
  shape     = { "enum", values = { "round", "square" }, default = "round" },
  position  = { "length", n = 3, doc = "pad centre in the carriage frame" },
  pads      = { "list", of = { "table", fields = { x = { "length" }, y = { "length", required = true } } } },
  orifice   = { "table", fields = { diameter = { "length", required = true } } },
  ratio     = { "dimensionless", range = { 0, 1 } },
  porous    = { "boolean", default = false },
  label     = { "string", optional = true },
  bearing   = { "ref:bearing", optional = true },
  h0        = { "length", default = "5 um" },
  sub       = { "table", fields = { a = { "number", default = 3 } } },
}

-- a good YAML file
local doc, marks = assert(core.load_yaml "fixtures/schema/pad_good.yaml")
local r, problems = schema.validate(doc, pad, { marks = marks })
eq(#problems, 0, "good file: " .. table.concat(problems, "\n"))
near(r.stiffness, 3e7, "stiffness in N/m")
near(r.mass, 0.2, "mass in kg")
near(r.gap, 8e-6, "gap in m")
near(r.supply, 6e5, "supply in Pa")
eq(r.count, 4, "integer")
eq(r.shape, "round", "enum")
near(r.position[1], 0.01, "list of lengths")
eq(r.position[3], 0, "a bare 0 is allowed for a quantity")
near(r.pads[2].y, 4e-3, "list of tables")
near(r.orifice.diameter, 1e-4, "nested table")
eq(r.ratio, 0.5, "dimensionless bare number")
eq(r.porous, false, "boolean")
near(r.h0, 5e-6, "default converted to SI")
eq(r.sub.a, 3, "nested default filled")
eq(r.area, nil, "optional absent stays nil")
assert(r ~= doc and r.pads ~= doc.pads, "result is a new table")

-- a bad YAML file: every problem, with position, path, expected and found
doc, marks = assert(core.load_yaml "fixtures/schema/pad_bad.yaml")
r, problems = schema.validate(doc, pad, { marks = marks })
local F = "fixtures/schema/pad_bad.yaml:"
has_problem(problems, F .. "1:1: unknown key 'stifness' (did you mean 'stiffness'?)")
has_problem(problems, F .. "1:1: missing required key 'stiffness' (stiffness, e.g. '30 N/um')")
has_problem(problems, F .. "2:7: mass: expected a mass in (0, 10] kg, found -1 kg")
has_problem(problems, F .. "3:6: gap: expected a length with a unit, found 8 (a bare number; write '8 m' if SI is meant)")
has_problem(problems, F .. "4:9: supply: expected a pressure (e.g. '5 bar'), found '6 mmm': unknown unit 'mmm' in '6 mmm'")
has_problem(problems, F .. "5:7: area: expected an area", "'kg' is a mass")
has_problem(problems, F .. "6:8: count: expected an integer, found 2.5")
has_problem(problems, F .. "7:8: shape: expected one of 'round', 'square', found 'rond' (did you mean 'round'?)")
has_problem(problems, F .. "8:11: position: expected a list of 3 length values, found a list of 2")
has_problem(problems, F .. "11:5: pads[2]: missing required key 'y' (length, e.g. '5 mm')")
has_problem(problems, F .. "11:15: pads[2]: unknown key 'z' (did you mean 'y'?)")
has_problem(problems, F .. "13:13: orifice.diameter: expected a finite number, found inf")
has_problem(problems, F .. "14:3: orifice: unknown key 'diamter' (did you mean 'diameter'?)")
has_problem(problems, F .. "15:8: ratio: expected a dimensionless number in [0, 1], found 1.5")
has_problem(problems, F .. "16:9: porous: expected true or false, found 'no'")
has_problem(problems, F .. "17:8: label: expected a string, found 12")
has_problem(problems, F .. "18:10: bearing: expected the name of a bearing, found 5")
eq(#problems, 17, "all problems collected: " .. table.concat(problems, "\n"))
for i = 2, #problems do
  local l1 = tonumber(problems[i - 1]:match ":(%d+):%d+:")
  local l2 = tonumber(problems[i]:match ":(%d+):%d+:")
  checks = checks + 1
  if l1 > l2 then fail("problems not sorted by line") end
end
for _, p in ipairs(problems) do
  checks = checks + 1
  if p:find("\n", 1, true) then fail("problem is not one line: " .. p) end
end

-- from Lua: numbers are SI; positions name the script
r, problems = schema.validate({ stiffness = 3e7, mass = 0.5, gap = "8 um", position = { 0, 0, 1e-3 },
                                orifice = { diameter = 1e-4 }, count = 0 },
                              pad, { source = "lua", where = "design.lua" })
eq(#problems, 1, "lua source")
has_problem(problems, "design.lua: count: expected an integer in [1, 64], found 0")
eq(r.stiffness, 3e7, "Lua number taken as SI")
near(r.gap, 8e-6, "Lua unit string")
r, problems = schema.validate({ stiffness = 0 / 0, orifice = { diameter = 1 } }, pad)
has_problem(problems, "stiffness: expected a finite number, found nan")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, gap = math.huge }, pad)
has_problem(problems, "gap: expected a finite number, found inf")
r, problems = schema.validate("not a table", pad, { where = "x.lua" })
has_problem(problems, "x.lua: expected a mapping, found 'not a table'")
r, problems = schema.validate({ stiffness = 1, orifice = {} }, pad)
has_problem(problems, "orifice: missing required key 'diameter'")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, pads = { x = 1 } }, pad)
has_problem(problems, "pads: expected a list (each element: a mapping), found a mapping")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, stiffnes = 2, orifce = 1 }, pad)
has_problem(problems, "unknown key 'stiffnes' (did you mean 'stiffness'?)")
has_problem(problems, "unknown key 'orifce' (did you mean 'orifice'?)")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, posit = 1 }, pad)
has_problem(problems, "unknown key 'posit' (did you mean 'position'?)")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, zzzzzz = 1 }, pad)
local p = has_problem(problems, "unknown key 'zzzzzz'")
eq(p:find("did you mean", 1, true), nil, "no suggestion when nothing is close")
r, problems = schema.validate({ stiffness = core.null, orifice = { diameter = 1 } }, pad)
has_problem(problems, "stiffness: expected a stiffness (e.g. '30 N/um'), found null")

-- resolver for ref:<kind>
local function resolve(kind, name)
  if name == "ab_40mm_5bar" then return true end
  return nil, ("unknown %s '%s' (did you mean 'ab_40mm_5bar'?)"):format(kind, name)
end
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, bearing = "ab_40mm_5bra" }, pad,
                              { resolve = resolve })
has_problem(problems, "bearing: unknown bearing 'ab_40mm_5bra' (did you mean 'ab_40mm_5bar'?)")
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, bearing = "ab_40mm_5bar" }, pad,
                              { resolve = resolve })
eq(#problems, 0, "resolved reference")
eq(r.bearing, "ab_40mm_5bar", "reference kept as its name")

-- a single entry as the schema; allow passes keys through
r, problems = schema.validate("3 bar", { "pressure" }, { source = "yaml" })
eq(r, 3e5, "single entry")
r, problems = schema.validate({ kind = "bearing", stiffness = 1, orifice = { diameter = 1 } }, pad,
                              { allow = { kind = true } })
eq(#problems, 0, "allowed key")
eq(r.kind, "bearing", "allowed key copied")

-- schema errors are raised (they are the template author's bugs)
local ok, err = pcall(schema.validate, {}, { x = { "lenght" } })
checks = checks + 1
assert(not ok and err:find("schema error at 'x': unknown type 'lenght'", 1, true), err)

-- describe and unit_of
local rows = schema.describe(pad)
local by = {}
for _, row in ipairs(rows) do by[row.path] = row end
eq(by.supply.unit, "Pa", "describe unit")
eq(by.supply.default, "5 bar", "describe default")
eq(by.supply.doc, "supply pressure (gauge)", "describe doc")
eq(by.mass.range[2], 10, "describe range")
eq(by["pads[].y"].type, "length", "describe list of tables")
eq(by["orifice.diameter"].required, true, "describe nested")
eq(rows[1].path, "area", "describe sorted")
eq(schema.unit_of "rot_damping", "N.m.s/rad", "unit_of")
eq(schema.unit_of "dimensionless", "1", "unit_of dimensionless")
eq(schema.unit_of "string", nil, "unit_of non-quantity")
for kind, u in pairs(schema.kinds) do
  checks = checks + 1
  assert(core.units_check(u[1]), "kind unit not known to UDUNITS: " .. u[1])
  assert(core.units_to_si(u[2], u[1]), "example does not convert: " .. u[2])
end

print(("test_schema: %d checks, %d bad-input cases, ok"):format(checks, bad_cases))
