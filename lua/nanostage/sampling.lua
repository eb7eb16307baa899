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
local api = require "nanostage.api"
local tolerances = require "nanostage.tolerances"

local M = {}

local MAX_NUMBERS = 10000000 -- points × dimensions of one design

local function whole(lo, hi, what)
  return api.is(what, function(v) return math.type(v) == "integer" and v >= lo and v <= hi end)
end
local RNG = api.is("a generator (core.rng)", function(v)
  return type(v) == "userdata" and getmetatable(v) == getmetatable(core.rng(1)) end)
local function num(v) return type(v) == "number" and v == v and math.abs(v) < math.huge end
-- a parameter as nanostage.tolerances resolves it (the fields its distribution uses)
local function is_param(p)
  if type(p) ~= "table" then return false end
  if p.dist == "choice" then
    if type(p.raw_values) ~= "table" or #p.raw_values == 0 then return false end
    if p.weights ~= nil then
      if type(p.weights) ~= "table" or #p.weights ~= #p.raw_values then return false end
      for _, w in ipairs(p.weights) do if not (num(w) and w > 0) then return false end end
    end
    return true
  end
  local need = ({ normal = { "nominal", "sigma" }, uniform = { "nominal", "half_width" },
                  truncated_normal = { "nominal", "sigma", "lower", "upper" } })[p.dist]
  if not need then return false end
  for _, k in ipairs(need) do if not num(p[k]) then return false end end
  return p.dist ~= "truncated_normal" or (p.sigma > 0 and p.lower < p.upper)
end
local PARAM = api.is("a parameter of tolerances.resolve ({dist, nominal, sigma | half_width | ...})", is_param)
-- the factors of M.factors: each {first, dims, params, group?}; returns the columns they need, or nil
local function columns(fs)
  if type(fs) ~= "table" or #fs == 0 then return nil end
  local d = 0
  for _, f in ipairs(fs) do
    if type(f) ~= "table" or math.type(f.first) ~= "integer" or math.type(f.dims) ~= "integer" or f.first < 1
       or f.dims < 1 or type(f.params) ~= "table" then return nil end
    if f.group then
      local L = type(f.group) == "table" and f.group.cholesky
      if type(L) ~= "table" or #L ~= f.dims or #f.params ~= f.dims then return nil end
      for i = 1, f.dims do
        if type(L[i]) ~= "table" or type(f.params[i]) ~= "table" or not num(f.params[i].nominal) then return nil end
        for j = 1, i do if not num(L[i][j]) then return nil end end
      end
    elseif not is_param(f.params[1]) then
      return nil
    end
    d = math.max(d, f.first + f.dims - 1)
  end
  return d
end
local FACTORS = api.is("the factors of sampling.factors", function(v) return columns(v) ~= nil end)
local UNITS = api.list_of("a list of numbers in (0, 1)", api.is("", function(u) return type(u) == "number" and u > 0 and u < 1 end))
local MATRIX = api.is("a list of equally long lists of numbers in (0, 1)", function(X)
  if type(X) ~= "table" or #X == 0 then return false end
  for _, r in ipairs(X) do if not (UNITS.test(r) and #r == #X[1]) then return false end end
  return true
end)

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
  api.arg("sampling.lhs", 1, "r", r, RNG)
  api.arg("sampling.lhs", 2, "n", n, whole(1, MAX_NUMBERS, "a whole number of points"))
  api.arg("sampling.lhs", 3, "d", d, whole(1, MAX_NUMBERS // n, ("a whole number of dimensions (n d ≤ %d)"):format(MAX_NUMBERS)))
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
  api.arg("sampling.unit", 1, "method", method, api.is("random, lhs or sobol", function(v)
    return v == "random" or v == "lhs" or v == "sobol" end))
  api.arg("sampling.unit", 2, "n", n, whole(1, MAX_NUMBERS // 2, "a whole number of points"))
  api.arg("sampling.unit", 3, "d", d, whole(1, MAX_NUMBERS // (2 * n), ("a whole number of dimensions (2 n d ≤ %d)"):format(MAX_NUMBERS)))
  if method == "sobol" then
    local P = core.sobol(two and 2 * d or d, n + 1)
    local A, B = {}, two and {} or nil
    for i = 1, n do
      A[i] = table.move(P[i + 1], 1, d, 1, {})
      if two then B[i] = table.move(P[i + 1], d + 1, 2 * d, 1, {}) end
    end
    return A, B
  end
  api.arg("sampling.unit", 4, "seed", seed, whole(1, 4294967295, "a whole number in [1, 4294967295]"))
  local r = core.rng(seed)
  if method == "random" then
    return random_rows(r, n, d), two and random_rows(r, n, d) or nil
  end
  return M.lhs(r, n, d), two and M.lhs(r, n, d) or nil
end

-- the factors of a resolved tolerance spec (nanostage.tolerances): each
-- parameter outside a group is a factor of one dimension, in path order;
-- then each correlated group, one factor of its members' dimensions.
-- factor = {name, params = {p, ...}, group = g | nil, dims, first (its first column)}
function M.factors(spec)
  api.arg("sampling.factors", 1, "spec", spec, api.is("a spec of tolerances.resolve", function(v)
    return type(v) == "table" and getmetatable(v) == tolerances.Spec end))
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
  api.arg("sampling.value", 1, "p", p, PARAM)
  api.arg("sampling.value", 2, "u", u, api.is("a number in [0, 1]", function(v) return type(v) == "number" and v >= 0 and v <= 1 end))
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
  api.arg("sampling.point", 1, "factors", factors, FACTORS)
  api.arg("sampling.point", 2, "urow", urow, api.is("a unit point with a coordinate per column of the factors",
    function(v) return UNITS.test(v) and #v >= columns(factors) end))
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
  api.arg("sampling.saltelli", 1, "A", A, MATRIX)
  api.arg("sampling.saltelli", 2, "B", B, api.is("a matrix of A's shape", function(v) return MATRIX.test(v) and #v == #A and #v[1] == #A[1] end))
  api.arg("sampling.saltelli", 3, "factors", factors, api.is("factors within A's columns", function(v)
    if type(v) ~= "table" or #v == 0 then return false end
    for _, f in ipairs(v) do
      if type(f) ~= "table" or math.type(f.first) ~= "integer" or math.type(f.dims) ~= "integer" or f.first < 1
         or f.dims < 1 or f.first + f.dims - 1 > #A[1] then return false end
    end
    return true
  end))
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
