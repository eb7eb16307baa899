-- fuzz_dump driver: the input as a model dump (JSON, docs/DUMP.md) decoded
-- with cjson.safe and given to core.model under pcall; a model that builds
-- gets its static equilibrium. Failures must be messages.
local core = require "nanostage.core"
local cjson = require "cjson.safe"

local fuzz = dofile(NS_FUZZ_DIR .. "/messages.lua")

return function(input)
  local desc = cjson.decode(input)
  if type(desc) ~= "table" then return end
  local ok, m = pcall(core.model, desc)
  if not ok then
    if tostring(m):find "not enough memory" then return end
    return fuzz.check_message("core.model", m, input)
  end
  local eq, err = m:equilibrium()
  if not eq then return fuzz.check_message("equilibrium", err, input) end
  if type(eq.residual) ~= "number" then error("equilibrium: no residual", 0) end
end
