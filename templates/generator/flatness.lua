-- Flatness: the error map e(u, v) of a guide surface (docs/MODEL.md §4.4); the
-- library kind `flatness`. A spec is attached to a surface, whose region
-- fixes the random map's size and a granite grade's tolerance.
local T = {
  name = "flatness",
  component = "flatness",
  doc = "Flatness error of a guide surface: none, waviness, random (PV-scaled), grid (CSV), polynomial.",
  params = {
    map = { "enum", values = { "none", "waviness", "random", "grid", "polynomial" }, default = "none",
            doc = "map kind" },
    -- random
    tolerance = { "length", optional = true, range = { 0 }, open = true, doc = "random: peak-to-valley over the surface" },
    grade = { "enum", values = { "AA", "A", "B" }, optional = true,
              doc = "random: granite plate grade; tolerance (40 + D²/25)·1e-6 in ×1, ×2, ×4 (D the diagonal in inches)" },
    lambda_min = { "length", default = "10 mm", range = { 0 }, open = true, doc = "random: shortest wavelength" },
    lambda_max = { "length", default = 0, range = { 0 }, doc = "random: longest wavelength (0: the surface size)" },
    exponent = { "number", default = 2, doc = "random: radial PSD ∝ f^-exponent" },
    seed = { "integer", default = 1, range = { 0 }, doc = "random: generator seed" },
    -- waviness
    components = { "list", optional = true, doc = "waviness: cosine components", of = { "table", fields = {
      amplitude = { "length", required = true, doc = "amplitude (half the component's PV)" },
      wavelength = { "length", required = true, range = { 0 }, open = true, doc = "wavelength" },
      angle = { "angle", default = 0, doc = "direction of the wave vector from u toward v" },
      phase = { "angle", default = 0, doc = "phase at (0, 0)" },
    } } },
    -- grid
    file = { "file", optional = true, doc = "grid: CSV (corner, u...; v, heights...), relative to the YAML file or absolute" },
    coord_unit = { "length", default = "1 mm", range = { 0 }, open = true, doc = "grid: unit of the CSV coordinates" },
    height_unit = { "length", default = "1 um", range = { 0 }, open = true, doc = "grid: unit of the CSV heights" },
    -- polynomial
    poly = { "table", optional = true, doc = "polynomial about the surface centre: a0 + a_u u + a_v v + a_uu u² + a_vv v² + a_uv u v (SI: m, 1, 1, 1/m)", fields = {
      a0 = { "length", default = 0, doc = "offset" },
      a_u = { "number", default = 0, doc = "slope along u" },
      a_v = { "number", default = 0, doc = "slope along v" },
      a_uu = { "number", default = 0, doc = "bow along u, 1/m" },
      a_vv = { "number", default = 0, doc = "bow along v, 1/m" },
      a_uv = { "number", default = 0, doc = "twist, 1/m" },
    } },
  },
}

local INCH = 0.0254

-- the grade tolerance (m) of a region {u0, u1, v0, v1} (m)
function T.grade_tolerance(grade, region)
  local D = math.sqrt((region[2] - region[1]) ^ 2 + (region[4] - region[3]) ^ 2) / INCH
  local f = ({ AA = 1, A = 2, B = 4 })[grade]
  return f * (40 + D * D / 25) * 1e-6 * INCH
end

-- the kernel map description (nslua_map_from_table, core.map) of a validated
-- spec on a surface region {u0, u1, v0, v1} (m)
function T.describe(spec, region)
  local k = spec.map
  if k == "none" then return { kind = "none" } end
  if k == "random" then
    assert(region, "flatness: a random map needs the surface region")
    local pv = spec.tolerance
    if spec.grade then pv = T.grade_tolerance(spec.grade, region) end
    if not pv then error("flatness: a random map needs 'tolerance' or 'grade'", 0) end
    return { kind = "random", pv = pv, lambda_min = spec.lambda_min, lambda_max = spec.lambda_max,
             exponent = spec.exponent, seed = spec.seed, region = { region[1], region[2], region[3], region[4] } }
  elseif k == "waviness" then
    if not spec.components then error("flatness: a waviness map needs 'components'", 0) end
    return { kind = "waviness", components = spec.components }
  elseif k == "grid" then
    if not spec.file then error("flatness: a grid map needs 'file'", 0) end
    return { kind = "grid", file = spec.file, coord_unit = spec.coord_unit, height_unit = spec.height_unit }
  end
  local p = spec.poly or {}
  local cu = region and 0.5 * (region[1] + region[2]) or 0
  local cv = region and 0.5 * (region[3] + region[4]) or 0
  return { kind = "polynomial", a0 = p.a0, a_u = p.a_u, a_v = p.a_v, a_uu = p.a_uu, a_vv = p.a_vv, a_uv = p.a_uv,
           centre = { cu, cv } }
end

return T
