-- Tests of core.units_to_si and core.units_check: conversions to SI and the messages for bad quantities.
local core = require "nanostage.core"

local checks, bad_cases = 0, 0

local function fail(msg) error(msg, 2) end

-- text in target converts to want (relative tolerance 1e-12)
local function si(text, target, want)
  checks = checks + 1
  local got, err = core.units_to_si(text, target)
  if not got then fail(("'%s' -> %s: %s"):format(text, target, err)) end
  if math.abs(got - want) > 1e-12 * math.abs(want) then
    fail(("'%s' -> %s: expected %.17g, got %.17g"):format(text, target, want, got))
  end
end

-- text in target is rejected with a message containing every substring
local function rejects(text, target, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  local got, err = core.units_to_si(text, target)
  if got ~= nil then fail(("'%s' -> %s: expected an error, got %s"):format(text, target, tostring(got))) end
  for _, s in ipairs { ... } do
    if not err:find(s, 1, true) then fail(("'%s' -> %s: message %q lacks %q"):format(text, target, err, s)) end
  end
end

-- conversions (references: SI prefixes and definitions; 1 bar = 1e5 Pa, 1 in = 25.4 mm)
si("5 mm", "m", 5e-3)
si("5mm", "m", 5e-3)
si("  250 mm/s ", "m/s", 0.25)
si("5 bar", "Pa", 5e5)
si("120 N/um", "N/m", 1.2e8)
si("30 N/µm", "N/m", 3e7)      -- micro sign U+00B5
si("3 μm", "m", 3e-6)          -- Greek mu U+03BC
si("1.5e-3 kg*m^2", "kg.m2", 1.5e-3)
si("2 g.cm2", "kg.m2", 2e-7)
si("500 N.s/m", "N.s/m", 500)
si("1e4 N.m/rad", "N.m/rad", 1e4)
si("10 kHz", "Hz", 1e4)
si("10 ms", "s", 0.01)
si("9.81 m/s2", "m/s2", 9.81)
si("1.81e-5 Pa.s", "Pa.s", 1.81e-5)
si("20 degC", "K", 293.15)
si("1 in", "m", 0.0254)
si("180 deg", "rad", math.pi)
si("10 urad", "rad", 1e-5)
si("0.2 %", "1", 2e-3)
si("10 ppm", "1", 1e-5)
si("12", "1", 12)
si("-.5 mm", "m", -5e-4)
si("0 mm", "m", 0)
checks = checks + 1
assert(math.type(core.units_to_si("12", "1")) == "float", "results are floats")

-- bad quantities
rejects("5 mmm", "m", "unknown unit 'mmm' in '5 mmm'")
rejects("5 kg", "m", "cannot convert '5 kg' to m", "incompatible dimensions", "'kg' is a mass", "'m' is a length")
rejects("5 bar", "N/m", "'bar' is a pressure", "is a stiffness")
rejects("abc", "m", "'abc' is not a quantity (expected a number with a unit, e.g. '5 mm')")
rejects("", "m", "is not a quantity")
rejects("mm 5", "m", "is not a quantity")
rejects("12", "m", "'12' has no unit; expected a quantity in m")
rejects("12", "rad", "has no unit")
rejects("nan m", "m", "not a finite number")
rejects("-inf mm", "m", "not a finite number")
rejects("1e999 m", "m", "not a finite number")
rejects("5 m", "zorg", "unknown unit 'zorg' (target unit)")
rejects("5 m\0x", "m", "contains NUL")
rejects(("1"):rep(300) .. " m", "m", "too long")

-- units_check
checks = checks + 1
assert(core.units_check "N.m.s/rad" == true)
local ok, err = core.units_check "furlongz"
checks, bad_cases = checks + 1, bad_cases + 1
assert(ok == nil and err == "unknown unit 'furlongz'", err)
ok, err = core.units_check ""
assert(ok == nil and err:find "invalid unit", err)

-- wrong arguments raise Lua errors
checks = checks + 1
assert(not pcall(core.units_to_si, "5 mm"), "missing target must raise")
assert(not pcall(core.units_to_si, {}, "m"), "a table must raise")
assert(not pcall(core.units_check), "units_check() must raise")

print(("test_units: %d checks, %d bad-input cases, ok"):format(checks, bad_cases))
