-- The estimators of the tolerance Monte Carlo (docs/MONTE_CARLO.md, with
-- the formulas): sample statistics and percentiles, histograms, the yield's
-- Wilson score interval, standardized regression coefficients, first-order
-- (Saltelli 2010) and total (Jansen 1999) Sobol' indices, and percentile
-- bootstrap intervals. Pure functions on lists of numbers.
--   local est = require "nanostage.estimators"
--   local lo, hi = est.wilson(45, 50)
local core = require "nanostage.core"
local api = require "nanostage.api"

local M = {}

local NUMS = api.list_of("a list of numbers", "number")
local SOME = api.is("a non-empty list of numbers", function(v) return NUMS.test(v) and #v > 0 end)
local ROWS = api.is("a non-empty list of equally long lists of numbers", function(X)
  if not api.list_of("", api.list_of("", "number")).test(X) or #X == 0 or #X[1] == 0 then return false end
  for _, r in ipairs(X) do if #r ~= #X[1] then return false end end
  return true
end)
local function whole(lo, hi, what)
  return api.is(what, function(v) return math.type(v) == "integer" and v >= lo and v <= hi end)
end
local CONF = api.is("a confidence in (0, 1)", function(v) return type(v) == "number" and v > 0 and v < 1 end)

-- the mean and the sample standard deviation (n − 1) of xs
function M.mean_std(xs)
  api.arg("estimators.mean_std", 1, "xs", xs, SOME)
  local n, s = #xs, 0
  for i = 1, n do s = s + xs[i] end
  local m = s / n
  local q = 0
  for i = 1, n do q = q + (xs[i] - m) ^ 2 end
  return m, n > 1 and math.sqrt(q / (n - 1)) or 0
end

-- the p-quantile (p in [0, 1]) of xs by linear interpolation between order
-- statistics (Hyndman–Fan type 7: h = (n − 1) p)
function M.quantile(xs, p)
  api.arg("estimators.quantile", 1, "xs", xs, SOME)
  api.arg("estimators.quantile", 2, "p", p, api.is("a number in [0, 1]", function(v) return type(v) == "number" and v >= 0 and v <= 1 end))
  local s = table.move(xs, 1, #xs, 1, {})
  table.sort(s)
  local h = (#s - 1) * p
  local lo = math.floor(h)
  if lo + 1 >= #s then return s[#s] end
  return s[lo + 1] + (h - lo) * (s[lo + 2] - s[lo + 1])
end

-- a histogram of xs in nbins equal bins over [min, max]: edges (nbins + 1), counts
function M.histogram(xs, nbins)
  api.arg("estimators.histogram", 1, "xs", xs, SOME)
  api.arg("estimators.histogram", 2, "nbins", nbins, whole(1, 10000, "a whole number of bins in [1, 10000]"))
  local lo, hi = math.huge, -math.huge
  for _, x in ipairs(xs) do lo, hi = math.min(lo, x), math.max(hi, x) end
  if hi <= lo then hi = lo + (lo ~= 0 and math.abs(lo) * 1e-6 or 1e-12) end
  local edges, counts = {}, {}
  for b = 0, nbins do edges[b + 1] = lo + (hi - lo) * b / nbins end
  for b = 1, nbins do counts[b] = 0 end
  for _, x in ipairs(xs) do
    local b = math.min(nbins, math.floor((x - lo) / (hi - lo) * nbins) + 1)
    counts[b] = counts[b] + 1
  end
  return edges, counts
end

-- the Wilson score interval of a binomial proportion: k successes in n
-- trials at confidence conf (default 0.95), z = Φ⁻¹(1 − (1 − conf)/2):
-- (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n). Returns lo, hi.
function M.wilson(k, n, conf)
  api.arg("estimators.wilson", 2, "n", n, whole(1, math.maxinteger, "a whole number of trials ≥ 1"))
  api.arg("estimators.wilson", 1, "k", k, whole(0, n, "a whole number of successes in [0, n]"))
  api.arg("estimators.wilson", 3, "conf", conf, CONF, true)
  local z = core.gauss_quantile(1 - (1 - (conf or 0.95)) / 2)
  local p = k / n
  local d = 1 + z * z / n
  local c = (p + z * z / (2 * n)) / d
  local h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
  return math.max(0, c - h), math.min(1, c + h)
end

-- standardized regression coefficients: the least-squares fit y = b0 + Σ b_k
-- x_k over the rows X (lists of numbers), SRC_k = b_k σ(x_k)/σ(y); returns
-- {src...}, R² (nil when the fit is singular: a constant column, too few rows).
-- Solved on the centred, scaled columns (normal equations by core.solve).
function M.src(X, y)
  api.arg("estimators.src", 1, "X", X, ROWS)
  api.arg("estimators.src", 2, "y", y, api.is("a list of numbers, one per row of X", function(v) return NUMS.test(v) and #v == #X end))
  local n, d = #y, #X[1]
  if n <= d + 1 then return nil end
  local my, sy = M.mean_std(y)
  local mx, sx = {}, {}
  for k = 1, d do
    local col = {}
    for i = 1, n do col[i] = X[i][k] end
    mx[k], sx[k] = M.mean_std(col)
    if sx[k] == 0 then return nil end
  end
  if sy == 0 then return nil end
  local Z = {}
  for i = 1, n do
    Z[i] = {}
    for k = 1, d do Z[i][k] = (X[i][k] - mx[k]) / sx[k] end
  end
  local A, b = {}, {}
  for j = 1, d do
    A[j], b[j] = {}, 0
    for k = 1, d do
      local s = 0
      for i = 1, n do s = s + Z[i][j] * Z[i][k] end
      A[j][k] = s
    end
    for i = 1, n do b[j] = b[j] + Z[i][j] * (y[i] - my) / sy end
  end
  local ok, c = pcall(core.solve, A, b)
  if not ok or not c then return nil end
  local res, tot = 0, 0
  for i = 1, n do
    local f = 0
    for k = 1, d do f = f + c[k] * Z[i][k] end
    res, tot = res + ((y[i] - my) / sy - f) ^ 2, tot + ((y[i] - my) / sy) ^ 2
  end
  return c, 1 - res / tot
end

-- Sobol' indices from the Saltelli design over the rows `rows` (default all):
-- yA[j], yB[j], yAB[f][j] the outputs at A, B and A_B^(f). V = the variance of
-- {yA, yB} (2n values, divided by 2n); first order (Saltelli et al. 2010,
-- Table 2 (b)): S_f = (1/n) Σ yB_j (yAB_fj − yA_j) / V; total (Jansen 1999):
-- T_f = (1/2n) Σ (yA_j − yAB_fj)² / V. Returns S, T (lists over f), V; S and
-- T are nil where V = 0.
function M.sobol(yA, yB, yAB, rows)
  api.arg("estimators.sobol", 1, "yA", yA, SOME)
  api.arg("estimators.sobol", 2, "yB", yB, api.is("a list of numbers as long as yA", function(v) return NUMS.test(v) and #v == #yA end))
  api.arg("estimators.sobol", 3, "yAB", yAB, api.is("a list of lists of numbers as long as yA", function(v)
    if type(v) ~= "table" then return false end
    for _, y in ipairs(v) do if not (NUMS.test(y) and #y == #yA) then return false end end
    return #v > 0
  end))
  api.arg("estimators.sobol", 4, "rows", rows, api.is("a list of row numbers of yA", function(v)
    if type(v) ~= "table" then return false end
    for _, j in ipairs(v) do if not (math.type(j) == "integer" and j >= 1 and j <= #yA) then return false end end
    return #v > 0
  end), true)
  if not rows then
    rows = {}
    for j = 1, #yA do rows[j] = j end
  end
  local n = #rows
  local s = 0
  for _, j in ipairs(rows) do s = s + yA[j] + yB[j] end
  local m = s / (2 * n)
  local V = 0
  for _, j in ipairs(rows) do V = V + (yA[j] - m) ^ 2 + (yB[j] - m) ^ 2 end
  V = V / (2 * n)
  local S, T = {}, {}
  if V == 0 then return nil, nil, 0 end
  for f, y in ipairs(yAB) do
    local a, b = 0, 0
    for _, j in ipairs(rows) do
      a = a + yB[j] * (y[j] - yA[j])
      b = b + (yA[j] - y[j]) ^ 2
    end
    S[f], T[f] = a / n / V, b / (2 * n) / V
  end
  return S, T, V
end

-- a percentile bootstrap: stat(rows) over nboot resamples of {1..n} drawn with
-- replacement by rng:integer; stat returns a list of numbers (nil entries
-- allowed); returns lo, hi lists (the (1 − conf)/2 and (1 + conf)/2 quantiles
-- of each entry, conf default 0.95), nil entries where a resample gave none
function M.bootstrap(n, nboot, rng, stat, conf)
  api.arg("estimators.bootstrap", 1, "n", n, whole(1, 1000000, "a whole number of rows in [1, 1000000]"))
  api.arg("estimators.bootstrap", 2, "nboot", nboot, whole(0, 100000, "a whole number of resamples in [0, 100000]"))
  api.arg("estimators.bootstrap", 3, "rng", rng, api.is("a generator (core.rng)", function(v)
    return type(v) == "userdata" and getmetatable(v) == getmetatable(core.rng(1)) end))
  api.arg("estimators.bootstrap", 4, "stat", stat, "function")
  api.arg("estimators.bootstrap", 5, "conf", conf, CONF, true)
  conf = conf or 0.95
  local draws = {}
  for b = 1, nboot do
    local rows = {}
    for i = 1, n do rows[i] = rng:integer(n) + 1 end
    local v = stat(rows)
    if type(v) ~= "table" then error(("estimators.bootstrap: stat returned %s, not a list of numbers"):format(type(v)), 2) end
    for k, x in pairs(v) do
      draws[k] = draws[k] or {}
      if type(x) == "number" and x == x then table.insert(draws[k], x) end
    end
  end
  local lo, hi = {}, {}
  for k, xs in pairs(draws) do
    if #xs > 0 then
      lo[k], hi[k] = M.quantile(xs, (1 - conf) / 2), M.quantile(xs, (1 + conf) / 2)
    end
  end
  return lo, hi
end

return M
