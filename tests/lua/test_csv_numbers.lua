-- The numbers of the result files (timeseries.csv): the shortest decimal form
-- that reads back as the same double (core.format_number, the CSV writer's
-- formatter): exact forms of chosen values, the round trip of 200 000 doubles
-- of random bit patterns, and a run's CSV read back equal to its columns.
local ns = require "nanostage"
local check = require "check"
local fmt = ns.core.format_number

local cases = {
  { 0.0, "0" }, { -0.0, "-0" }, { 0.1, "0.1" }, { 1 / 3, "0.3333333333333333" }, { -2.5, "-2.5" },
  { 1e-4, "0.0001" }, { 1.5e-5, "1.5e-5" }, { 1e16, "10000000000000000" }, { 1e17, "1e+17" },
  { 5e-324, "5e-324" }, { 1.7976931348623157e308, "1.7976931348623157e+308" },
  { 2.2250738585072014e-308, "2.2250738585072014e-308" }, { 0.021814470209834014, "0.021814470209834014" },
  { -4.815649982947701e-9, "-4.815649982947701e-9" }, { math.huge, "inf" }, { -math.huge, "-inf" },
}
for _, c in ipairs(cases) do check.eq(fmt(c[1]), c[2], ("format_number(%.17g)"):format(c[1])) end
check.eq(fmt(0 / 0):gsub("^-", ""), "nan", "format_number(nan)")

-- round trip over random bit patterns (every exponent, subnormals included)
local seed, bad, longest = 12345, 0, 0
local function next32()
  seed = (seed * 1103515245 + 12345) % 2147483648
  local hi = seed
  seed = (seed * 1103515245 + 12345) % 2147483648
  return (hi << 16) ~ seed
end
for _ = 1, 200000 do
  local x = string.unpack("<d", string.pack("<I4I4", next32() & 0xffffffff, next32() & 0xffffffff))
  if x == x and x ~= math.huge and x ~= -math.huge then
    local s = fmt(x)
    longest = math.max(longest, #s)
    -- (+ 0.0: an integral form reads as a Lua integer; a CSV reader's strtod reads a double)
    if tonumber(s) + 0.0 ~= x or #s > #("%.17g"):format(x) then
      bad = bad + 1
      if bad <= 5 then print(("not shortest round trip: %.17g -> %s"):format(x, s)) end
    end
  end
end
check.eq(bad, 0, "random doubles that do not read back, or print longer than %.17g")
print(("200000 random doubles: every one reads back; the longest form %d characters"):format(longest))

-- a run's CSV: every number reads back as the column's double
local r = ns.stage("single_axis_reference"):simulate()
local dir = check.tmpdir "csv_numbers"
r:write(dir)
local f = assert(io.open(dir .. "/timeseries.csv"))
local header = f:read "l"
local names = r.core:columns()
local cols = {}
for j, n in ipairs(names) do if n ~= "phase" then cols[j] = r:column(n) end end
local i, mism = 0, 0
for line in f:lines() do
  i = i + 1
  local j = 0
  for field in (line .. ","):gmatch "([^,]*)," do
    j = j + 1
    if cols[j] and j > 1 and tonumber(field) ~= cols[j][i] then mism = mism + 1 end
  end
end
f:close()
check.ok(i == #cols[1] and i > 1000, ("the CSV has every sample (%d rows, %d samples)"):format(i, #cols[1]))
check.ok(header:find("^t %[s%],phase,"), "the header: " .. header:sub(1, 40))
check.eq(mism, 0, "CSV numbers that differ from the run's columns")
check.done "test_csv_numbers"
