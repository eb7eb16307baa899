-- Benchmark: cost against model size. A generated family of N-body models
-- (tests/bench/train.lua: a train of N carriages on pads, coupled by
-- flexures) is integrated over one short move with each integrator. Reports the states, elements, the cost of one
-- right-hand side, and the wall time per simulated second and per
-- (body × element-of-a-body) so that linear growth shows as a constant; the
-- dense-vs-KLU crossover of the BDF integrators is where bdf_klu's time
-- drops below bdf_dense's. Times are CPU times of this process (os.clock). Writes a Markdown table.
--   build/nanostage run tests/bench/bench_scaling.lua [-o FILE.md] [--sizes 4,8,16,32,64]
local ns = require "nanostage"
local core = ns.core

local sizes = { 4, 8, 16, 32, 64 }
for i = 1, #arg do
  if arg[i] == "--sizes" and arg[i + 1] then
    sizes = {}
    for n in arg[i + 1]:gmatch "%d+" do sizes[#sizes + 1] = tonumber(n) end
  end
end
local train = dofile((arg[0]:match "^(.*)/[^/]*$" or ".") .. "/train.lua")

local lines = {
  "| bodies | states | elements | integrator | RHS, µs | RHS per element, ns | steps | RHS evals | Jacobians | CPU s | CPU per simulated s | CPU / (bodies × CPU per body of the smallest) |",
  "|---|---|---|---|---|---|---|---|---|---|---|---|",
}
local per4 = {}
local crossover
for _, n in ipairs(sizes) do
  local d = train(n)
  local walls = {}
  for _, integ in ipairs { "adams", "bdf_dense", "bdf_klu" } do
    d.settings.integrator = integ
    local model = core.model(d)
    local eq = assert(model:equilibrium())
    -- CPU times (os.clock: this process), so that a shared machine's load
    -- does not enter the ratios
    local t_rhs, count = math.huge, math.max(200, 40000 // n)
    for _ = 1, 3 do
      local c0 = os.clock()
      core.bench_rhs(model, eq.x, 0.02, count)
      t_rhs = math.min(t_rhs, (os.clock() - c0) / count)
    end
    local c0 = os.clock()
    local run = model:simulate(eq.x)
    local cpu = os.clock() - c0
    assert(run:ok())
    local st = run:stats()
    local info = model:info()
    local T = run:column("t")
    local sim_s = T[#T] - T[1]
    walls[integ] = cpu
    if n == sizes[1] then per4[integ] = cpu / n end
    lines[#lines + 1] = ("| %d | %d | %d | %s | %.2f | %.1f | %d | %d | %d | %.3f | %.2f | %.2f |"):format(n, info.nstate,
      #d.elements, integ, t_rhs * 1e6, t_rhs * 1e9 / #d.elements, st.steps, st.rhs_evals + st.jac_rhs_evals,
      st.jac_evals, cpu, cpu / sim_s, cpu / (n * per4[integ]))
  end
  if not crossover and walls.bdf_klu < walls.bdf_dense then crossover = n end
end
lines[#lines + 1] = ""
lines[#lines + 1] = crossover and ("bdf_klu is faster than bdf_dense from %d bodies on (of %s)."):format(crossover,
  table.concat(sizes, ", ")) or "bdf_dense was faster than bdf_klu at every size measured."
local text = table.concat(lines, "\n") .. "\n"
io.write(text)
local out = ns.output(nil)
if out then assert(core.fs_write_atomic(out, text)) end
