-- fuzz_dump driver: the input as a model dump (JSON, docs/DUMP.md) decoded
-- with cjson.safe and given to core.model under pcall; a model that builds
-- gets its static equilibrium. Failures must be messages.
local core = require "nanostage.core"
local cjson = require "cjson.safe"

-- a run-time error inside our Lua code ("x.lua:12: attempt to index ...")
-- is a bug; the same words copied from the input are not
local input_text = ""
local function check_message(what, msg)
  if type(msg) ~= "string" then error(what .. ": message is not a string", 0) end
  if msg:find "%.lua:%d+: attempt to " and not input_text:find("attempt", 1, true) then
    error(what .. ": internal error: " .. msg, 0)
  end
end

return function(input)
  input_text = input
  local desc = cjson.decode(input)
  if type(desc) ~= "table" then return end
  local ok, m = pcall(core.model, desc)
  if not ok then
    if tostring(m):find "not enough memory" then return end
    return check_message("core.model", m)
  end
  local eq, err = m:equilibrium()
  if not eq then return check_message("equilibrium", err) end
  if type(eq.residual) ~= "number" then error("equilibrium: no residual", 0) end
end
