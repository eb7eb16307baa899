-- The error object of the package (docs/API.md, "Errors"): one shape from
-- the kernel's error values (kernel/include/ns_error.h) up through the glue.
--   code  the kernel's code (NS_ETOUCHDOWN = -3, ...; 0 for an error found in Lua)
--   kind  "input" | "solver" | "touch-down" | "divergence" | "io" | "cancelled"
--   what  the element, body, component or file:line it concerns ("" if none)
--   t     the simulation time in s (nil when time does not apply)
--   msg   the whole message, as printed; tostring(err) is msg
-- A function of the package that fails raises such an object (error(obj, 0));
-- pcall gives it back, and `errors.of(value)` turns whatever was raised
-- (an object or a plain message) into one.
--   local errors = require "nanostage.errors"
--   local ok, e = pcall(stage.simulate, stage, {})
--   if not ok then e = errors.of(e); print(e.kind, e.what, e.t, e.msg) end
local api = require "nanostage.api"

local M = {}

M.KINDS = { "input", "solver", "touch-down", "divergence", "io", "cancelled" }
local is_kind = {}
for _, k in ipairs(M.KINDS) do is_kind[k] = true end

local Error = {}
Error.__index = Error
Error.__name = "nanostage.error"
function Error.__tostring(e) return e.msg end

-- errors.new{kind, msg, what, t, code} -> an error object
function M.new(f)
  if type(f) ~= "table" then error(("errors.new: expected a table of fields, got %s"):format(type(f)), 2) end
  if not is_kind[f.kind] then
    error(("errors.new: kind must be one of %s, got %s"):format(table.concat(M.KINDS, ", "), api.excerpt(f.kind)), 2)
  end
  if type(f.msg) ~= "string" then error("errors.new: msg must be a string", 2) end
  if f.what ~= nil and type(f.what) ~= "string" then error("errors.new: what must be a string or nil", 2) end
  local t = tonumber(f.t)
  if t and t ~= t then t = nil end -- the kernel's NaN: no time
  return setmetatable({ code = math.tointeger(f.code) or 0, kind = f.kind, what = f.what or "", t = t,
                        msg = f.msg }, Error)
end

-- whether v is an error object
function M.is(v) return getmetatable(v) == Error end

-- errors.raise{...}: raises errors.new{...} (with no position prefix)
function M.raise(f) error(M.new(f), 0) end

-- errors.of(v[, kind]) -> v if it is an error object, else one of kind
-- (default "input") whose message is tostring(v)
function M.of(v, kind)
  if M.is(v) then return v end
  return M.new { kind = kind or "input", msg = tostring(v) }
end

-- errors.kernel(context, msg, kind, code, what, t) -> the error object of a
-- kernel failure: model:equilibrium() and run:ok() return msg, kind, code,
-- what, t after their nil / false; context starts the message ("stage 'x': ")
function M.kernel(context, msg, kind, code, what, t)
  api.arg("errors.kernel", 1, "context", context, "string")
  api.arg("errors.kernel", 2, "msg", msg, "string")
  api.arg("errors.kernel", 5, "what", what, "string", true)
  return M.new { kind = kind, code = code, what = what, t = t, msg = context .. msg }
end

-- errors.fields(e) -> a plain table of e's fields (for JSON, a worker's pipe)
function M.fields(e)
  if not M.is(e) then
    error(("errors.fields: bad argument #1 'e' (expected an error object of errors.new, got %s)"):format(type(e)), 2)
  end
  return { code = e.code, kind = e.kind, what = e.what, t = e.t, msg = e.msg }
end

return M
