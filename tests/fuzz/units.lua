-- fuzz_units driver: the input as a quantity for core.units_to_si (target
-- chosen by the input's length), as a unit for core.units_check, and as a
-- target unit. Results must be finite numbers or nil, message.
local core = require "nanostage.core"

local targets = { "m", "1", "N/m", "kg.m2", "Pa", "rad", "K", "N.m.s/rad", "m/s2", "Hz" }

local function check(v, e, what)
  if v == nil then
    if type(e) ~= "string" then error(what .. ": nil without a message", 0) end
  elseif not (type(v) == "number" and v == v and v > -math.huge and v < math.huge) then
    error(what .. ": not a finite number: " .. tostring(v), 0)
  end
end

return function(input)
  local t = targets[#input % #targets + 1]
  check(core.units_to_si(input, t), select(2, core.units_to_si(input, t)), "units_to_si")
  local ok, e = core.units_check(input)
  if not ok and type(e) ~= "string" then error("units_check: nil without a message", 0) end
  local v, e2 = core.units_to_si("1.5 " .. input, t)
  check(v, e2, "units_to_si(1.5 unit)")
  local okt = core.units_to_si("1 m", input)
  if okt ~= nil and type(okt) ~= "number" then error("units_to_si(target): not a number", 0) end
end
