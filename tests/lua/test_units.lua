-- Tests of core.units_to_si and core.units_check: conversions to SI and the messages for bad quantities.
local core = require "nanostage.core"

local check = require "check"

-- text in target converts to want (relative tolerance 1e-12)
local function si(text, target, want)
  local got, err = core.units_to_si(text, target)
  check.rel(got, want, 1e-12, ("'%s' -> %s (%s)"):format(text, target, tostring(err)))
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
check.ok(math.type(core.units_to_si("12", "1")) == "float", "results are floats")

-- bad quantities
check.rejects({ "unknown unit 'mmm' in '5 mmm'" }, core.units_to_si, "5 mmm", "m")
check.rejects({ "cannot convert '5 kg' to m", "incompatible dimensions", "'kg' is a mass", "'m' is a length" }, core.units_to_si, "5 kg", "m")
check.rejects({ "'bar' is a pressure", "is a stiffness" }, core.units_to_si, "5 bar", "N/m")
check.rejects({ "'abc' is not a quantity (expected a number with a unit, e.g. '5 mm')" }, core.units_to_si, "abc", "m")
check.rejects({ "is not a quantity" }, core.units_to_si, "", "m")
check.rejects({ "is not a quantity" }, core.units_to_si, "mm 5", "m")
check.rejects({ "'12' has no unit; expected a quantity in m" }, core.units_to_si, "12", "m")
check.rejects({ "has no unit" }, core.units_to_si, "12", "rad")
check.rejects({ "not a finite number" }, core.units_to_si, "nan m", "m")
check.rejects({ "not a finite number" }, core.units_to_si, "-inf mm", "m")
check.rejects({ "not a finite number" }, core.units_to_si, "1e999 m", "m")
check.rejects({ "unknown unit 'zorg' (target unit)" }, core.units_to_si, "5 m", "zorg")
check.rejects({ "contains NUL" }, core.units_to_si, "5 m\0x", "m")
check.rejects({ "too long" }, core.units_to_si, ("1"):rep(300) .. " m", "m")

-- units_check
check.ok(core.units_check "N.m.s/rad" == true, "units_check of a good unit")
local err = check.rejects({ "unknown unit 'furlongz'" }, core.units_check, "furlongz")
assert(err == "unknown unit 'furlongz'", err)
local ok
ok, err = core.units_check ""
assert(ok == nil and err:find "invalid unit", err)

-- wrong arguments raise Lua errors
check.ok(not pcall(core.units_to_si, "5 mm"), "missing target must raise")
assert(not pcall(core.units_to_si, {}, "m"), "a table must raise")
assert(not pcall(core.units_check), "units_check() must raise")

check.done "test_units"
