-- The tolerance Monte Carlo's designs and estimators against analytic
-- results, without running a stage (docs/MONTE_CARLO.md): GSL's Sobol' points,
-- Latin-hypercube strata, the seed's reproducibility, the Wilson interval,
-- SRC of a linear model, Sobol' indices of a linear model and of the Ishigami
-- function (closed forms), the bootstrap, truncated and correlated draws.
local core = require "nanostage.core"
local est = require "nanostage.estimators"
local sampling = require "nanostage.sampling"
local check = require "check"

-- GSL's Sobol' sequence: its first points in 3 dimensions are the dyadic
-- points of Bratley & Fox (1988): (1/2, 1/2, 1/2), (3/4, 1/4, 3/4), (1/4, 3/4, 1/4), (3/8, 3/8, 5/8)
local P = core.sobol(3, 4)
local want = { { 0.5, 0.5, 0.5 }, { 0.75, 0.25, 0.75 }, { 0.25, 0.75, 0.25 }, { 0.375, 0.375, 0.625 } }
for i = 1, 4 do
  for k = 1, 3 do check.eq(P[i][k], want[i][k], ("sobol point %d, coordinate %d"):format(i, k)) end
end
-- the design skips GSL's first point (½, …, ½): A = points 2 … n + 1, first d coordinates; B the next d
local A, B = sampling.unit("sobol", 3, 2, 1, true)
local P4 = core.sobol(4, 4)
for i = 1, 3 do
  check.eq(A[i][1], P4[i + 1][1], "sobol A = GSL's point i + 1, coordinate 1")
  check.eq(A[i][2], P4[i + 1][2], "sobol A, coordinate 2")
  check.eq(B[i][1], P4[i + 1][3], "sobol B = coordinates d + 1 …")
  check.eq(B[i][2], P4[i + 1][4], "sobol B, coordinate 2d")
end
check.raises({ "dimension must be in [1, 40]" }, core.sobol, 41, 2)

-- the seed: MT19937's documented first output for seed 5489 (the reference
-- implementation's default seed) is 3499211612; uniform_pos divides by 2^32
check.eq(core.rng(5489):uniform(), 3499211612 / 4294967296, "MT19937 seed 5489, first draw")
check.raises({ "[1, 4294967295]" }, core.rng, 0)
for _, m in ipairs { "random", "lhs" } do
  local a1, b1 = sampling.unit(m, 20, 3, 7, true)
  local a2, b2 = sampling.unit(m, 20, 3, 7, true)
  local a3 = sampling.unit(m, 20, 3, 8, true)
  local same, differ = true, false
  for i = 1, 20 do
    for k = 1, 3 do
      same = same and a1[i][k] == a2[i][k] and b1[i][k] == b2[i][k]
      differ = differ or a1[i][k] ~= a3[i][k]
    end
  end
  check.ok(same, m .. ": the same seed gives the same design, bit for bit")
  check.ok(differ, m .. ": another seed another design")
end

-- Latin hypercube: in every dimension each of the n strata [j/n, (j+1)/n) holds exactly one point
local n = 37
local L = sampling.lhs(core.rng(3), n, 4)
for k = 1, 4 do
  local seen = {}
  for i = 1, n do
    local j = math.floor(L[i][k] * n)
    check.ok(j >= 0 and j < n and not seen[j], ("lhs: dimension %d, point %d in its own stratum"):format(k, i))
    seen[j] = true
  end
end

-- Wilson score interval, hand-computed: 45 of 50, z = 1.959963984540054:
-- p̂ = 0.9, (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²))/(1 + z²/n) = [0.78639769, 0.95652424]
local lo, hi = est.wilson(45, 50)
check.near(lo, 0.7863976856252035, 1e-12, "Wilson 45/50, lower")
check.near(hi, 0.9565242350681096, 1e-12, "Wilson 45/50, upper")
lo, hi = est.wilson(0, 50)
check.near(lo, 0, 1e-15, "Wilson 0/50, lower")
check.near(hi, 0.07134759913335872, 1e-12, "Wilson 0/50, upper: z²/(n + z²)")

-- quantiles (type 7) and the histogram
check.near(est.quantile({ 4, 1, 3, 2 }, 0.5), 2.5, 1e-15, "median of 1..4")
check.near(est.quantile({ 4, 1, 3, 2 }, 0.25), 1.75, 1e-15, "quartile: h = 0.75")
local edges, counts = est.histogram({ 0, 0.1, 0.6, 1 }, 2)
check.ok(edges[1] == 0 and edges[3] == 1 and counts[1] == 2 and counts[2] == 2, "histogram: two bins")

-- SRC of an exact linear model y = 1 + Σ a_k x_k: b = a, SRC_k = a_k σ(x_k)/σ(y), R² = 1
local a = { 1, -2, 3 }
local X, y = {}, {}
for i, row in ipairs(sampling.lhs(core.rng(11), 50, 3)) do
  X[i], y[i] = row, 1 + a[1] * row[1] + a[2] * row[2] + a[3] * row[3]
end
local src, r2 = est.src(X, y)
local _, sy = est.mean_std(y)
for k = 1, 3 do
  local col = {}
  for i = 1, #X do col[i] = X[i][k] end
  local _, sx = est.mean_std(col)
  check.near(src[k], a[k] * sx / sy, 1e-10, "SRC of the linear model, factor " .. k)
end
check.near(r2, 1, 1e-12, "R² of an exact linear model")

-- Sobol' indices of y = Σ a_k x_k, x_k ~ U(0, 1) independent: S_k = T_k = a_k²/Σ a²
local function design(method, N, d, f)
  local A_, B_ = sampling.unit(method, N, d, 5, true)
  local factors = {}
  for k = 1, d do factors[k] = { first = k, dims = 1 } end
  local AB = sampling.saltelli(A_, B_, factors)
  local yA, yB, yAB = {}, {}, {}
  for j = 1, N do yA[j], yB[j] = f(A_[j]), f(B_[j]) end
  for k = 1, d do
    yAB[k] = {}
    for j = 1, N do yAB[k][j] = f(AB[k][j]) end
  end
  return yA, yB, yAB
end
local lin = function(u) return a[1] * u[1] + a[2] * u[2] + a[3] * u[3] end
local sa2 = 1 + 4 + 9
for _, case in ipairs { { "sobol", 4096, 0.01 }, { "random", 8192, 0.05 }, { "lhs", 8192, 0.05 } } do
  local S, T = est.sobol(design(case[1], case[2], 3, lin))
  for k = 1, 3 do
    check.near(S[k], a[k] ^ 2 / sa2, case[3], ("%s: linear model, first-order index %d"):format(case[1], k))
    check.near(T[k], a[k] ^ 2 / sa2, case[3], ("%s: linear model, total index %d"):format(case[1], k))
  end
end

-- Ishigami, y = sin x1 + 7 sin² x2 + 0.1 x3⁴ sin x1, x ~ U(−π, π): V1 = ½(1 + bπ⁴/5)², V2 = a²/8,
-- V13 = b²π⁸·8/225 (Ishigami & Homma 1990; Saltelli et al. 2010): S = (0.3139, 0.4424, 0), T = (0.5576, 0.4424, 0.2437)
local ia, ib = 7, 0.1
local ish = function(u)
  local x1, x2, x3 = math.pi * (2 * u[1] - 1), math.pi * (2 * u[2] - 1), math.pi * (2 * u[3] - 1)
  return math.sin(x1) + ia * math.sin(x2) ^ 2 + ib * x3 ^ 4 * math.sin(x1)
end
local V1, V2, V13 = 0.5 * (1 + ib * math.pi ^ 4 / 5) ^ 2, ia ^ 2 / 8, ib ^ 2 * math.pi ^ 8 * 8 / 225
local V = V1 + V2 + V13
local yA, yB, yAB = design("sobol", 8192, 3, ish)
local S, T, Vest = est.sobol(yA, yB, yAB)
check.rel(Vest, V, 0.01, "Ishigami variance")
check.near(S[1], V1 / V, 0.02, "Ishigami S1")
check.near(S[2], V2 / V, 0.02, "Ishigami S2")
check.near(S[3], 0, 0.02, "Ishigami S3")
check.near(T[1], (V1 + V13) / V, 0.02, "Ishigami T1")
check.near(T[2], V2 / V, 0.02, "Ishigami T2")
check.near(T[3], V13 / V, 0.02, "Ishigami T3")

-- the bootstrap interval of the indices covers the exact values and narrows with N
local function ci_width(N)
  local ya, yb, yab = design("random", N, 3, ish)
  local lo_, hi_ = est.bootstrap(N, 200, core.rng(9), function(rows)
    local s, t = est.sobol(ya, yb, yab, rows)
    return { s[1], t[3] }
  end)
  return lo_, hi_
end
local lo1, hi1 = ci_width(512)
local lo2, hi2 = ci_width(4096)
check.ok(lo2[1] <= V1 / V and V1 / V <= hi2[1], "bootstrap interval of S1 at N = 4096 covers the exact value")
check.ok(lo2[2] <= V13 / V and V13 / V <= hi2[2], "bootstrap interval of T3 at N = 4096 covers the exact value")
check.ok(hi2[1] - lo2[1] < hi1[1] - lo1[1], "the interval narrows from N = 512 to 4096")

-- the distributions' transforms: uniform ±, a normal's quantiles, a truncated normal inside its bounds
local p_u = { dist = "uniform", nominal = 2, half_width = 0.5 }
check.near(sampling.value(p_u, 0.25), 1.75, 1e-15, "uniform at u = 1/4")
local p_n = { dist = "normal", nominal = 1, sigma = 0.1 }
check.near(sampling.value(p_n, 0.975), 1 + 0.1 * 1.959963984540054, 1e-12, "normal at u = 0.975")
local p_t = { dist = "truncated_normal", nominal = 0, sigma = 1, lower = 2, upper = 3 }
check.near(sampling.value(p_t, 0), 2, 1e-9, "truncated normal at u → 0: the lower bound")
check.near(sampling.value(p_t, 1 - 1e-16), 3, 1e-6, "truncated normal at u → 1: the upper bound")
-- the median of N(0,1) truncated to [2, 3]: Φ⁻¹((Φ(2) + Φ(3))/2)
local _, q2 = core.gauss_cdf(2)
local _, q3 = core.gauss_cdf(3)
check.near(sampling.value(p_t, 0.5), -core.gauss_quantile((q2 + q3) / 2), 1e-12, "truncated normal's median")
local p_c = { dist = "choice", raw_values = { "a", "b", "c" }, values = { "a", "b", "c" }, weights = { 1, 2, 1 } }
check.eq(sampling.value(p_c, 0.2), "a", "choice: first quarter")
check.eq(sampling.value(p_c, 0.5), "b", "choice: the middle half")
check.eq(select(2, sampling.value(p_c, 0.9)), 2, "choice: its index for the regression")

-- a correlated group: the sample correlation of x = c + L z approaches ρ
local Lc = assert(core.cholesky { { 0.04, 0.6 * 0.2 * 0.5 }, { 0.6 * 0.2 * 0.5, 0.25 } })
local grp = { name = "g", members = { { path = "a", nominal = 1, sigma = 0.2 }, { path = "b", nominal = -1, sigma = 0.5 } },
  cholesky = Lc }
local fac = { { name = "g", params = grp.members, group = grp, dims = 2, first = 1 } }
local xa, xb = {}, {}
for i, u in ipairs((sampling.unit("sobol", 4096, 2, 1))) do
  local v = sampling.point(fac, u)
  xa[i], xb[i] = v.a, v.b
end
local ma, sa = est.mean_std(xa)
local mb, sb = est.mean_std(xb)
local cov = 0
for i = 1, #xa do cov = cov + (xa[i] - ma) * (xb[i] - mb) end
cov = cov / (#xa - 1)
check.near(ma, 1, 2e-3, "group: mean of a")
check.near(sa, 0.2, 2e-3, "group: σ of a")
check.near(sb, 0.5, 5e-3, "group: σ of b")
check.near(cov / (sa * sb), 0.6, 0.01, "group: correlation 0.6")
check.rejects({ "not positive definite" }, core.cholesky, { { 1, 2 }, { 2, 1 } })
check.rejects({ "not symmetric" }, core.cholesky, { { 1, 0.5 }, { 0.4, 1 } })

check.done "test_mc_estimators"
