-- Tests of the bearing-curve tools and generator bindings: Richards fits
-- (core.fit_richards), the constant equivalent, the lumped orifice model
-- (core.orifice_curve, bearings.from_orifice), the S2c library trio, flatness
-- maps and floor vibration from library specs (core.map, core.vibration),
-- and the messages for bad input.
local core = require "nanostage.core"
local bearings = require "nanostage.bearings"
local library = require "nanostage.library"
local template = require "nanostage.template"
template.register_kinds()

local checks, bad_cases = 0, 0
local function fail(msg) error(msg, 2) end
local function rel(got, want, tol, what)
  checks = checks + 1
  if type(got) ~= "number" or math.abs(got - want) > tol * math.abs(want) then
    fail(("%s: expected %.10g within %g relative, got %s"):format(what, want, tol, tostring(got)))
  end
end
local function ok(cond, what)
  checks = checks + 1
  if not cond then fail(what) end
end
local function contains(s, what, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  if type(s) ~= "string" then fail(what .. ": expected a message, got " .. tostring(s)) end
  for _, sub in ipairs { ... } do
    if not s:find(sub, 1, true) then fail(("%s: %q lacks %q"):format(what, s, sub)) end
  end
end
local function raises(what, fn, ...)
  local okk, err = pcall(fn)
  if okk then fail(what .. ": expected an error") end
  contains(tostring(err), what, ...)
end

local function richards(r, h) -- reference: docs/MODEL.md eq. 1
  return r.a / (1 + math.exp(r.b - r.c * h / (r.h_unit or 1e-6))) ^ (1 / r.d)
end

-- 1. synthetic data: the fit recovers known coefficients (reference: the
-- generating coefficients; exact data, so to 1e-6 relative)
for _, r in ipairs {
  { a = 212.70, b = -6.723, c = -1.085, d = 5.384 },  -- orifice-like
  { a = 280.0, b = -2.715, c = -0.543, d = 1.0 },     -- porous-like (logistic)
  { a = 90.0, b = -4.0, c = -0.6, d = 2.5 },
} do
  local h, F = {}, {}
  for i = 0, 24 do h[#h + 1] = (3 + 0.5 * i) * 1e-6; F[#F + 1] = richards(r, h[#h]) end
  local fit, err = core.fit_richards(h, F)
  ok(fit, "synthetic fit: " .. tostring(err))
  for _, k in ipairs { "a", "b", "c", "d" } do rel(fit[k], r[k], 1e-6, "synthetic fit " .. k) end
  ok(fit.rms_residual < 1e-8 and fit.warning == nil, "synthetic fit residual")
  print(("synthetic a=%g: recovered a %.9g b %.9g c %.9g d %.9g in %d iterations"):format(r.a, fit.a, fit.b, fit.c, fit.d, fit.iterations))
end

-- 2. the 4/5/6 bar load-gap CSVs (fixtures/fit: points of the lumped orifice model) (reference: RMS residual < 1 N, issue 4;
-- the coefficients of docs/PARAMETERS.md to 0.1 %)
local want = { ["4"] = { 164.93, -6.583, -0.992, 5.004 }, ["5"] = { 212.70, -6.723, -1.085, 5.384 },
               ["6"] = { 261.21, -6.895, -1.180, 5.795 } }
for _, bar in ipairs { "4", "5", "6" } do
  local h, F = bearings.read_csv(("fixtures/fit/orifice40_%sbar.csv"):format(bar))
  local fit = assert(bearings.fit({ h = h, F = F }))
  print(("%s bar CSV: a %.3f b %.4f c %.4f d %.4f, RMS residual %.3f N, max %.3f N"):format(bar, fit.a, fit.b, fit.c, fit.d, fit.rms_residual, fit.max_residual))
  ok(fit.rms_residual < 1.0, bar .. " bar CSV: RMS residual < 1 N")
  for i, k in ipairs { "a", "b", "c", "d" } do rel(fit[k], want[bar][i], 1e-3, bar .. " bar CSV fit " .. k) end
end

-- 3. bad fits and bad data
local h5, F5 = bearings.read_csv "fixtures/fit/orifice40_5bar.csv"
local r, err = core.fit_richards(h5, F5, { max_iter = 2 })
ok(r == nil, "max_iter 2 must not converge")
contains(err, "non-convergence", "fit did not converge after 2 iterations: ")
do -- a V-shaped curve Richards cannot follow: a warning, not an error
  local h, F = {}, {}
  for i = 0, 24 do h[#h + 1] = (3 + 0.5 * i) * 1e-6; F[#F + 1] = 50 + 10 * math.abs(0.5 * i - 6) end
  local f = assert(core.fit_richards(h, F, { max_iter = 500 }))
  contains(f.warning, "poor fit warning", "poor fit", "1 % of the load range")
  -- an oscillating curve: the fit does not converge, nil and the reason
  for i = 1, #h do F[i] = 150 + 30 * math.sin(3 + 0.5 * (i - 1)) end
  contains(select(2, core.fit_richards(h, F, { max_iter = 500 })), "oscillating data",
           "fit did not converge after 500 iterations")
end
contains(select(2, core.fit_richards({ 1e-6, 2e-6 }, { 1 })), "length", "same length")
contains(select(2, core.fit_richards({ 1e-6, 2e-6, 3e-6, 4e-6, "x" }, { 1, 2, 3, 4, 5 })), "non-number", "h[5]")
contains(select(2, core.fit_richards({ 1e-6, 2e-6, 3e-6, 4e-6, 5e-6 }, { 5, 4, 3, 2, -1 })), "negative load", "F must be > 0")
raises("bad load CSV", function() bearings.read_csv "fixtures/fit/load_bad.csv" end, "fixtures/fit/load_bad.csv:3:5:", "not a number", "oops")

-- 4. constant-stiffness equivalent (reference: same force and stiffness at
-- the rated gap, docs/MODEL.md §2.1, to 1e-9 relative)
local A = template.load "aerostatic"
for _, name in ipairs { "orifice_40mm_5bar", "orifice_40mm_5bar_measured", "porous_40mm_5bar" } do
  local b = library.load("bearing", name)
  local nl = A.load(b)
  local hr = A.rated_gap(nl, 100, name) -- 60 N load plus a 40 N constant preload per pad
  local eq = A.equivalent(nl, hr)
  local f1, k1 = core.load_eval(nl, hr)
  local f2, k2 = core.load_eval(eq, hr)
  rel(f2, f1, 1e-9, name .. " equivalent force")
  rel(k2, k1, 1e-9, name .. " equivalent stiffness")
  rel(f1, 100, 1e-9, name .. " rated gap carries load plus preload")
  print(("%s: rated gap %.4f um, f %.3f N, k %.3f N/um (equivalent identical)"):format(name, hr * 1e6, f1, k1 * 1e-6))
end

-- 5. lumped orifice model (reference: docs/PARAMETERS.md worked example, load
-- within 2 %) and the one-call datasheet -> Richards
local Wt = { [4e5] = { 163, 151, 120, 84, 56, 32 }, [5e5] = { 209, 190, 145, 98, 65, 38 }, [6e5] = { 257, 228, 167, 111, 74, 43 } }
local gaps = { 4e-6, 6e-6, 8e-6, 10e-6, 12e-6, 15e-6 }
for ps, row in pairs(Wt) do
  local W, K = core.orifice_curve({ supply = ps }, gaps)
  for i, w in ipairs(row) do rel(W[i], w, 0.02, ("orifice %g Pa at %g um"):format(ps, gaps[i] * 1e6)) end
  ok(K[3] > 0, "orifice stiffness positive at 8 um")
end
local b, fit = bearings.from_orifice({ diameter = "40 mm", orifice_diameter = "0.1 mm", feed_radius = "2 mm",
                                       supply = "5 bar", viscosity = "1.81e-5 Pa.s", temperature = "293 K" },
                                     { h_min = "3 um", h_max = "15 um", n = 25 })
ok(b.model == "table" and #b.table.h == 25, "from_orifice: a table bearing")
for i, k in ipairs { "a", "b", "c", "d" } do rel(b.richards[k], want["5"][i], 1e-3, "from_orifice Richards " .. k) end
print(("from_orifice 5 bar: a %.3f b %.4f c %.4f d %.4f, RMS residual %.3f N"):format(fit.a, fit.b, fit.c, fit.d, fit.rms_residual))
contains(select(2, core.orifice_curve({ supply = -1e4 }, { 5e-6 })), "supply below ambient", "supply", "above ambient")
contains(select(2, core.orifice_curve({ pad_radius = 0 }, { 5e-6 })), "zero radius", "radius")
contains(select(2, core.orifice_curve({}, { -1e-6 })), "negative gap", "gaps[1]", "gap")
raises("bad unit", function() bearings.from_orifice({ supply = "5 kg" }) end, "supply")

-- 6. the S2c trio: equal rated stiffness within 1 % (reference: model A's
-- stiffness at its peak), each linear sub-table its equivalent
local kA
for _, name in ipairs { "s2c_orifice_4bar_peak", "s2c_orifice_6bar", "s2c_porous_5bar" } do
  local bb = library.load("bearing", name)
  local f, k = core.load_eval(A.load(bb), bb.linear.hr)
  kA = kA or k
  rel(k, kA, 0.01, name .. " rated stiffness equals model A's")
  rel(k, bb.linear.k0, 0.01, name .. " k0")
  rel(f, bb.linear.f0, 1e-4, name .. " f0")
  print(("%s: h_r %.4f um, k %.4f N/um, f_air %.3f N"):format(name, bb.linear.hr * 1e6, k * 1e-6, f))
end
do -- model A is rated at its maximum stiffness
  local bb = library.load("bearing", "s2c_orifice_4bar_peak")
  local hp, kp = bearings.peak_stiffness(A.load(bb), 3e-6, 15e-6)
  rel(bb.linear.hr, hp, 1e-3, "model A at its peak")
end
do -- the modified AB_bs_h bearing at 6 um is stiffer than the original at 8 um
  local _, ko = core.load_eval(A.load(library.load("bearing", "orifice_40mm_5bar")), 8e-6)
  local _, km = core.load_eval(A.load(library.load("bearing", "orifice_40mm_5bar_modified")), 6e-6)
  print(("AB_bs_h pad stiffness: original at 8 um %.2f N/um, modified at 6 um %.2f N/um"):format(ko * 1e-6, km * 1e-6))
  ok(km > 1.2 * ko, "modified bearing stiffer")
end

-- 7. flatness maps from library specs and CSV files
local F = template.load "flatness"
local region = { -0.3, 0.3, -0.225, 0.225 } -- 600 x 450 mm
local spec = library.load("flatness", "granite_grade_aa")
local tol = F.grade_tolerance("AA", region)
rel(tol, 1.9e-6, 0.01, "grade AA 600x450 tolerance (docs/PARAMETERS.md 1.9 um)")
rel(F.grade_tolerance("AA", { 0, 0.3, 0, 0.3 }), 1.3e-6, 0.01, "grade AA 300x300 tolerance (1.3 um)")
local m = assert(core.map(F.describe(spec, region)))
local info = m:info()
rel(info.max - info.min, tol, 1e-9, "granite map PV = tolerance")
rel((m:pv(table.unpack(region))), tol, 1e-9, "granite map PV, independent search")
ok(#info.components == 256 and info.components[1].wavelength > 0, "random components reported")
print(("granite_grade_aa on 600x450 mm: tolerance %.4f um, realised PV %.12g um"):format(tol * 1e6, (info.max - info.min) * 1e6))
local wavy = assert(core.map(F.describe(library.load("flatness", "guide_0p5um_wavy"), { 0, 0.2, -0.02, 0.02 })))
rel(wavy:info().max - wavy:info().min, 0.5e-6, 1e-9, "wavy guide PV")
for _, c in ipairs(wavy:info().components) do
  ok(c.wavelength >= 20e-3 * (1 - 1e-9) and c.wavelength <= 60e-3 * (1 + 1e-9), "wavy guide wavelengths 20-60 mm")
end
local g = assert(core.map { kind = "grid", file = "fixtures/fit/plate_ok.csv", coord_unit = 1e-3, height_unit = 1e-6 })
rel(g:eval(0.05, 0.04), 0.30e-6, 1e-12, "grid node (50 mm, 40 mm)")
rel(g:eval(0.15, 0.08) + 1, 1, 1e-15, "grid node (150 mm, 80 mm) = 0")
contains(select(2, core.map { kind = "grid", file = "fixtures/fit/plate_missing.csv" }), "missing cell",
         "fixtures/fit/plate_missing.csv:3:8: missing cell")
contains(select(2, core.map { kind = "grid", file = "fixtures/fit/plate_nan.csv" }), "non-numeric cell",
         "fixtures/fit/plate_nan.csv:3:12: not a number: 'x7'")
contains(select(2, core.map { kind = "grid", file = "fixtures/fit/nonexistent.csv" }), "no file", "nonexistent.csv")
contains(select(2, core.map { kind = "random", pv = -1, lambda_min = 1e-3, region = { 0, 1, 0, 1 } }), "negative pv", "pv")
contains(select(2, core.map { kind = "waviness", components = { { amplitude = 1e-7 } } }), "no wavelength", "wavelength")

-- 8. floor vibration from library environments (reference: docs/PARAMETERS.md
-- VC criteria; the band RMS V·sqrt(ln 80 / b), b = 2^(1/6) − 2^(−1/6))
local E = template.load "environment"
ok(E.describe(library.load("environment", "quiet")) == nil, "quiet: ground at rest")
local bw = 2 ^ (1 / 6) - 2 ^ (-1 / 6)
for name, V in pairs { vc_c_floor = 12.5e-6, vc_e_floor = 3.12e-6 } do
  local v = assert(core.vibration(E.describe(library.load("environment", name))))
  rel(v:rms("x", "velocity"), V * math.sqrt(math.log(80) / bw), 1e-9, name .. " band RMS velocity")
  ok(v:rms("rx", "displacement") == 0, name .. ": no rotation")
  local c = v:components()
  ok(#c.z.f == 400 and c.z.f[1] >= 1 and c.z.f[400] <= 80, name .. " frequencies in the band")
  print(("%s: x RMS velocity %.3f um/s over 1-80 Hz, RMS displacement %.3f nm"):format(name, v:rms("x", "velocity") * 1e6, v:rms("x") * 1e9))
end
do -- custom white acceleration, per-direction RMS, reproducible
  local d = { preset = "custom", quantity = "acceleration", shape = "white", band = { 2, 50 },
              rms = { z = "1 mm/s2", rx = "1e-6 rad/s2" }, n = 100, jitter = 0.5, seed = 9 }
  local v1 = assert(core.vibration(E.describe { vibration = d }))
  local v2 = assert(core.vibration(E.describe { vibration = d }))
  rel(v1:rms("z", "acceleration"), 1e-3, 1e-12, "custom z RMS acceleration")
  rel(v1:rms("rx", "acceleration"), 1e-6, 1e-12, "custom rx RMS acceleration")
  local u1, ud1 = v1:eval(1.234)
  local u2, ud2 = v2:eval(1.234)
  ok(u1[3] == u2[3] and ud1[4] == ud2[4], "same seed, same samples")
end
contains(select(2, core.vibration { f_min = 80, f_max = 10, rms = { x = 1e-6 } }), "f_min >= f_max", "f_max", "f_min < f_max")
contains(select(2, core.vibration { rms = { z = -1e-6 } }), "negative rms", "rms.z", ">= 0")
contains(select(2, core.vibration { preset = "VC-Q" }), "unknown preset", "VC-Q")

print(("test_fit: %d checks, %d bad-input cases"):format(checks, bad_cases))
