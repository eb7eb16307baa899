-- The H-type with every disturbance at once — flatness errors on the three
-- motion planes and a VC-C floor under the clamped base — stays converged:
-- tolerances ×0.1 move no SB or PE metric of any error signal by more than
-- 1 % or 0.01 nm (nrad), and the disturbances do reach the errors.
local ns = require "nanostage"
local check = require "check"

local stage = ns.stage "htype_reference"
stage:set("flatness.bs_xy", "granite_grade_aa")
stage:set("flatness.bs_x", "guide_0p5um_wavy")
stage:set("flatness.bm_y", "guide_0p5um_wavy")
stage:set("environment", "vc_c_floor")

local base, tight = stage:simulate {}, stage:simulate { tol_scale = 0.1 }
local mb, mt = base:metrics(), tight:metrics()
local worst = check.converged(mb, mt, base:signals())
print(("flatness + VC-C floor: largest change of an SB/PE metric under tolerances x0.1: %.3g nm"):format(worst * 1e9))

-- the disturbances act: the flat, quiet stage has no z error; this one has
local flat = ns.stage("htype_reference"):simulate {}
check.ok(mb.e_z.AL.maxabs > 100 * flat:metrics().e_z.AL.maxabs + 1e-9,
  ("e_z %.3g nm with disturbances, %.3g nm without"):format(mb.e_z.AL.maxabs * 1e9, flat:metrics().e_z.AL.maxabs * 1e9))
check.done "test_generators_htype"
