-- The sample designs of the tolerance Monte Carlo (docs/MONTE_CARLO.md):
-- points in the unit hypercube (plain random, Latin hypercube, Sobol'), the
-- Saltelli matrices A, B and A_B^(f), and the transform of a unit point to
-- parameter values through each factor's distribution. Everything is
-- generated up front from the seed (GSL's MT19937, core.rng) or from GSL's
-- Sobol' sequence (core.sobol), so a design depends only on (method, seed,
-- N, factors), never on how its runs are distributed.
--   local sampling = require "nanostage.sampling"
--   local A, B = sampling.unit("lhs", 64, 3, 1, true)
local core = require "nanostage.core"

local M = {}

-- the random unit matrix: n rows of d uniforms in (0, 1), row by row
local function random_rows(r, n, d)
  local X = {}
  for i = 1, n do
    local row = {}
    for k = 1, d do row[k] = r:uniform() end
    X[i] = row
  end
  return X
end

-- a Latin hypercube of n points in d dimensions: in each dimension k the
-- points fall one in each of the n strata [j/n, (j+1)/n), stratum j of point
-- i = perm_k(i) (a Fisher–Yates shuffle), uniform within it; dimension by
-- dimension, each its shuffle then its n offsets
function M.lhs(r, n, d)
  local X = {}
  for i = 1, n do X[i] = {} end
  for k = 1, d do
    local perm = {}
    for i = 1, n do perm[i] = i - 1 end
    for i = n, 2, -1 do
      local j = r:integer(i) + 1
      perm[i], perm[j] = perm[j], perm[i]
    end
    for i = 1, n do X[i][k] = (perm[i] + r:uniform()) / n end
  end
  return X
end

-- sampling.unit(method, n, d, seed, two) -> A[, B]: n × d points in (0, 1)^d.
-- random: MT19937 (seed) uniforms, A row by row, then B; lhs: a Latin
-- hypercube A, then an independent one B, from one MT19937 (seed); sobol:
-- points 2 … n + 1 of GSL's Sobol' sequence in d dimensions (2d with two: A
-- its first d coordinates, B the last d; the seed is not used). GSL's first
-- point is (½, …, ½), whose halves A_1 = B_1 would make the first Saltelli
-- row a copy of itself, so it is skipped. two: also B.
function M.unit(method, n, d, seed, two)
  if method == "sobol" then
    local P = core.sobol(two and 2 * d or d, n + 1)
    local A, B = {}, two and {} or nil
    for i = 1, n do
      A[i] = table.move(P[i + 1], 1, d, 1, {})
      if two then B[i] = table.move(P[i + 1], d + 1, 2 * d, 1, {}) end
    end
    return A, B
  end
  local r = core.rng(seed)
  if method == "random" then
    return random_rows(r, n, d), two and random_rows(r, n, d) or nil
  elseif method == "lhs" then
    return M.lhs(r, n, d), two and M.lhs(r, n, d) or nil
  end
  error(("sampling: unknown method '%s' (random, lhs, sobol)"):format(tostring(method)), 2)
end

-- the factors of a resolved tolerance spec (nanostage.tolerances): each
-- parameter outside a group is a factor of one dimension, in path order;
-- then each correlated group, one factor of its members' dimensions.
-- factor = {name, params = {p, ...}, group = g | nil, dims, first (its first column)}
function M.factors(spec)
  local out, col = {}, 1
  for _, p in ipairs(spec.params) do
    if not spec.in_group[p.path] then
      out[#out + 1] = { name = p.path, params = { p }, dims = 1, first = col }
      col = col + 1
    end
  end
  for _, g in ipairs(spec.groups) do
    out[#out + 1] = { name = g.name, params = g.members, group = g, dims = #g.members, first = col }
    col = col + #g.members
  end
  return out, col - 1
end

local function clamp01(p) return math.min(math.max(p, 1e-300), 1 - 2 ^ -53) end

-- the standard normal truncated to [a, b] at the unit point u: Φ⁻¹ of the
-- mapped probability, in the lower tail's form (a > 0: by symmetry, so that a
-- far upper tail keeps its precision)
local function truncated(u, a, b)
  if a > 0 then return -truncated(1 - u, -b, -a) end
  local pa, pb = core.gauss_cdf(a), core.gauss_cdf(b)
  return core.gauss_quantile(clamp01(pa + u * (pb - pa)))
end

-- the value of parameter p at the unit coordinate u (one dimension);
-- returns the value (SI number, or the choice as written) and its number for
-- the regression (the choice's index from 0)
function M.value(p, u)
  if p.dist == "normal" then return p.nominal + p.sigma * core.gauss_quantile(u)
  elseif p.dist == "uniform" then return p.nominal + p.half_width * (2 * u - 1)
  elseif p.dist == "truncated_normal" then
    return p.nominal + p.sigma * truncated(u, p.lower / p.sigma, p.upper / p.sigma)
  end
  local w, total = p.weights, 0
  for i = 1, #p.values do total = total + (w and w[i] or 1) end
  local acc = 0
  for i = 1, #p.values do
    acc = acc + (w and w[i] or 1)
    if u * total < acc or i == #p.values then return p.raw_values[i], i - 1 end
  end
end

-- sampling.point(factors, urow) -> {path = value}, {path = number}: the
-- parameter values of one unit point (a group: x = centre + L z, z_j =
-- Φ⁻¹(u_j), L the Cholesky factor of its covariance)
function M.point(factors, urow)
  local values, numbers = {}, {}
  for _, f in ipairs(factors) do
    if f.group then
      local L, z = f.group.cholesky, {}
      for j = 1, f.dims do z[j] = core.gauss_quantile(urow[f.first + j - 1]) end
      for i, p in ipairs(f.params) do
        local x = p.nominal
        for j = 1, i do x = x + L[i][j] * z[j] end
        values[p.path], numbers[p.path] = x, x
      end
    else
      local p = f.params[1]
      local v, k = M.value(p, urow[f.first])
      values[p.path], numbers[p.path] = v, k or v
    end
  end
  return values, numbers
end

-- sampling.saltelli(A, B, factors) -> the rows of A_B^(f) for each factor f:
-- A with the columns of f from B (Saltelli et al. 2010)
function M.saltelli(A, B, factors)
  local out = {}
  for fi, f in ipairs(factors) do
    local M_ = {}
    for i = 1, #A do
      local row = table.move(A[i], 1, #A[i], 1, {})
      for k = f.first, f.first + f.dims - 1 do row[k] = B[i][k] end
      M_[i] = row
    end
    out[fi] = M_
  end
  return out
end

return M
