-- Tests of nanostage.schema: conversion to SI, defaults, and every problem message with its position.
local core = require "nanostage.core"
local schema = require "nanostage.schema"

local check = require "check"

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
check.eq(#problems, 0, "good file: " .. table.concat(problems, "\n"))
check.rel(r.stiffness, 3e7, 1e-12, "stiffness in N/m")
check.rel(r.mass, 0.2, 1e-12, "mass in kg")
check.rel(r.gap, 8e-6, 1e-12, "gap in m")
check.rel(r.supply, 6e5, 1e-12, "supply in Pa")
check.eq(r.count, 4, "integer")
check.eq(r.shape, "round", "enum")
check.rel(r.position[1], 0.01, 1e-12, "list of lengths")
check.eq(r.position[3], 0, "a bare 0 is allowed for a quantity")
check.rel(r.pads[2].y, 4e-3, 1e-12, "list of tables")
check.rel(r.orifice.diameter, 1e-4, 1e-12, "nested table")
check.eq(r.ratio, 0.5, "dimensionless bare number")
check.eq(r.porous, false, "boolean")
check.rel(r.h0, 5e-6, 1e-12, "default converted to SI")
check.eq(r.sub.a, 3, "nested default filled")
check.eq(r.area, nil, "optional absent stays nil")
assert(r ~= doc and r.pads ~= doc.pads, "result is a new table")

-- a bad YAML file: every problem, with position, path, expected and found
doc, marks = assert(core.load_yaml "fixtures/schema/pad_bad.yaml")
r, problems = schema.validate(doc, pad, { marks = marks })
local F = "fixtures/schema/pad_bad.yaml:"
check.has_problem(problems, { F .. "1:1: unknown key 'stifness' (did you mean 'stiffness'?)" })
check.has_problem(problems, { F .. "1:1: missing required key 'stiffness' (stiffness, e.g. '30 N/um')" })
check.has_problem(problems, { F .. "2:7: mass: expected a mass in (0, 10] kg, found -1 kg" })
check.has_problem(problems, { F .. "3:6: gap: expected a length with a unit, found 8 (a bare number; write '8 mm', or '8 m' if SI is meant)" })
check.has_problem(problems, { F .. "4:9: supply: expected a pressure (e.g. '5 bar'), found '6 mmm': unknown unit 'mmm' in '6 mmm'" })
check.has_problem(problems, { F .. "5:7: area: expected an area", "'kg' is a mass" })
check.has_problem(problems, { F .. "6:8: count: expected an integer, found 2.5" })
check.has_problem(problems, { F .. "7:8: shape: expected one of 'round', 'square', found 'rond' (did you mean 'round'?)" })
check.has_problem(problems, { F .. "8:11: position: expected a list of 3 length values, found a list of 2" })
check.has_problem(problems, { F .. "11:5: pads[2]: missing required key 'y' (length, e.g. '5 mm')" })
check.has_problem(problems, { F .. "11:15: pads[2]: unknown key 'z' (did you mean 'y'?)" })
check.has_problem(problems, { F .. "13:13: orifice.diameter: expected a finite number, found inf" })
check.has_problem(problems, { F .. "14:3: orifice: unknown key 'diamter' (did you mean 'diameter'?)" })
check.has_problem(problems, { F .. "15:8: ratio: expected a dimensionless number in [0, 1], found 1.5" })
check.has_problem(problems, { F .. "16:9: porous: expected true or false, found 'no'" })
check.has_problem(problems, { F .. "17:8: label: expected a string, found 12" })
check.has_problem(problems, { F .. "18:10: bearing: expected the name of a bearing, found 5" })
check.eq(#problems, 17, "all problems collected: " .. table.concat(problems, "\n"))
for i = 2, #problems do
  local l1 = tonumber(problems[i - 1]:match ":(%d+):%d+:")
  local l2 = tonumber(problems[i]:match ":(%d+):%d+:")
  check.ok(l1 <= l2, "problems not sorted by line")
end
for _, p in ipairs(problems) do check.ok(not p:find("\n", 1, true), "problem is not one line: " .. p) end

-- from a script: the same rule as YAML (a bare number is refused: 5 what?);
-- positions name the script
r, problems = schema.validate({ stiffness = 3e7, mass = "0.5 kg", gap = "8 um", position = { 0, 0, 1e-3 },
                                orifice = { diameter = "0.1 mm" }, count = 0 },
                              pad, { source = "lua", where = "design.lua" })
check.eq(#problems, 3, "lua source")
check.has_problem(problems, { "design.lua: count: expected an integer in [1, 64], found 0" })
check.has_problem(problems, { "design.lua: stiffness: expected a stiffness with a unit, found 30000000" })
check.has_problem(problems, { "design.lua: position[3]: expected a length with a unit, found 0.001" })
check.rel(r.gap, 8e-6, 1e-12, "Lua unit string")
-- a template's own values (its defaults): numbers are SI
r, problems = schema.validate({ stiffness = 3e7, mass = 0.5, gap = 8e-6, orifice = { diameter = 1e-4 } },
                              pad, { source = "template" })
check.eq(#problems, 0, "template source: " .. table.concat(problems, "; "))
check.eq(r.stiffness, 3e7, "a template's number taken as SI")
r, problems = schema.validate({ stiffness = 0 / 0, orifice = { diameter = 1 } }, pad)
check.has_problem(problems, { "stiffness: expected a finite number, found nan" })
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, gap = math.huge }, pad)
check.has_problem(problems, { "gap: expected a finite number, found inf" })
r, problems = schema.validate("not a table", pad, { where = "x.lua" })
check.has_problem(problems, { "x.lua: expected a mapping, found 'not a table'" })
r, problems = schema.validate({ stiffness = 1, orifice = {} }, pad)
check.has_problem(problems, { "orifice: missing required key 'diameter'" })
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, pads = { x = 1 } }, pad)
check.has_problem(problems, { "pads: expected a list (each element: a mapping), found a mapping" })
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, stiffnes = 2, orifce = 1 }, pad)
check.has_problem(problems, { "unknown key 'stiffnes' (did you mean 'stiffness'?)" })
check.has_problem(problems, { "unknown key 'orifce' (did you mean 'orifice'?)" })
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, posit = 1 }, pad)
check.has_problem(problems, { "unknown key 'posit' (did you mean 'position'?)" })
r, problems = schema.validate({ stiffness = 1, orifice = { diameter = 1 }, zzzzzz = 1 }, pad)
local p = check.has_problem(problems, { "unknown key 'zzzzzz'" })
check.eq(p:find("did you mean", 1, true), nil, "no suggestion when nothing is close")
r, problems = schema.validate({ stiffness = core.null, orifice = { diameter = 1 } }, pad)
check.has_problem(problems, { "stiffness: expected a stiffness (e.g. '30 N/um'), found null" })

-- resolver for ref:<kind>
local function resolve(kind, name)
  if name == "ab_40mm_5bar" then return true end
  return nil, ("unknown %s '%s' (did you mean 'ab_40mm_5bar'?)"):format(kind, name)
end
r, problems = schema.validate({ stiffness = "1 N/m", orifice = { diameter = "1 m" }, bearing = "ab_40mm_5bra" }, pad,
                              { resolve = resolve })
check.has_problem(problems, { "bearing: unknown bearing 'ab_40mm_5bra' (did you mean 'ab_40mm_5bar'?)" })
r, problems = schema.validate({ stiffness = "1 N/m", orifice = { diameter = "1 m" }, bearing = "ab_40mm_5bar" }, pad,
                              { resolve = resolve })
check.eq(#problems, 0, "resolved reference")
check.eq(r.bearing, "ab_40mm_5bar", "reference kept as its name")

-- a single entry as the schema; allow passes keys through
r, problems = schema.validate("3 bar", { "pressure" }, { source = "yaml" })
check.eq(r, 3e5, "single entry")
r, problems = schema.validate({ kind = "bearing", stiffness = "1 N/m", orifice = { diameter = "1 m" } }, pad,
                              { allow = { kind = true } })
check.eq(#problems, 0, "allowed key")
check.eq(r.kind, "bearing", "allowed key copied")

-- schema errors are raised (they are the template author's bugs)
local ok, err = pcall(schema.validate, {}, { x = { "lenght" } })
check.ok(not ok and err:find("schema error at 'x': unknown type 'lenght'", 1, true), err)

-- describe and unit_of
local rows = schema.describe(pad)
local by = {}
for _, row in ipairs(rows) do by[row.path] = row end
check.eq(by.supply.unit, "Pa", "describe unit")
check.eq(by.supply.default, "5 bar", "describe default")
check.eq(by.supply.doc, "supply pressure (gauge)", "describe doc")
check.eq(by.mass.range[2], 10, "describe range")
check.eq(by["pads[].y"].type, "length", "describe list of tables")
check.eq(by["orifice.diameter"].required, true, "describe nested")
check.eq(rows[1].path, "area", "describe sorted")
check.eq(schema.unit_of "rot_damping", "N.m.s/rad", "unit_of")
check.eq(schema.unit_of "dimensionless", "1", "unit_of dimensionless")
check.eq(schema.unit_of "string", nil, "unit_of non-quantity")
for kind, u in pairs(schema.kinds) do
  check.ok(core.units_check(u[1]), "kind unit not known to UDUNITS: " .. u[1])
  assert(core.units_to_si(u[2], u[1]), "example does not convert: " .. u[2])
end

check.done "test_schema"
