-- Shared by the fuzz drivers (loaded with dofile from NS_FUZZ_DIR).
local M = {}

-- msg must be a string and not a run-time error inside our Lua code
-- ("x.lua:12: attempt to index ..."), unless the input itself holds those words; raises otherwise
function M.check_message(what, msg, input)
  if type(msg) ~= "string" then error(what .. ": message is not a string", 0) end
  if msg:find "%.lua:%d+: attempt to " and not input:find("attempt", 1, true) then
    error(what .. ": internal error: " .. msg, 0)
  end
end

return M
