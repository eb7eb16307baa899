-- Benchmark: how fast core.load_yaml rejects the inputs its limits exist for
-- (deep nesting, alias bombs, oversized files), and how fast it loads a large
-- ordinary file. Run: nanostage run tests/bench/bench_yaml_limits.lua
local core = require "nanostage.core"

local function temp(writer)
  local name = os.tmpname()
  local f = assert(io.open(name, "wb"))
  writer(f)
  f:close()
  return name
end

local function bench(label, path, reps)
  reps = reps or 5
  local best, msg = math.huge, nil
  for _ = 1, reps do
    local t0 = os.clock()
    local doc, err = core.load_yaml(path)
    local dt = os.clock() - t0
    if dt < best then best = dt end
    msg = doc and "loaded" or err:gsub("^[^:]*:", "")
  end
  print(("%-34s %9.2f ms   %s"):format(label, best * 1e3, msg))
  return best
end

local cases = {
  { "flow nesting, 200k deep", function(f) f:write(("["):rep(200000), ("]"):rep(200000), "\n") end },
  { "block nesting, 200k deep", function(f) f:write(("- "):rep(200000), "x\n") end },
  { "billion laughs (9^9)", function(f)
      f:write('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n')
      for i = 1, 8 do
        local p, t = string.char(96 + i), string.char(97 + i)
        f:write(("%s: &%s [%s*%s]\n"):format(t, t, ("*" .. p .. ","):rep(8), p))
      end
    end },
  { "17 MB file (size cap)", function(f) local c = ("#"):rep(1 << 20) for _ = 1, 17 do f:write(c) end end },
  { "ordinary: 20k keys with units", function(f)
      for i = 1, 20000 do f:write(("k%d: {mass: %d kg, gap: 5 um, list: [1, 2, 3]}\n"):format(i, i)) end
    end },
}
local worst = 0
for _, c in ipairs(cases) do
  local path = temp(c[2])
  local t = bench(c[1], path)
  if c[1]:find "ordinary" == nil and t > worst then worst = t end
  os.remove(path)
end
print(("worst rejection: %.2f ms (target < 100 ms)"):format(worst * 1e3))
