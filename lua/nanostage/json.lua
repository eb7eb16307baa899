-- JSON for result files: a canonical encoder (sorted keys, round-trip
-- numbers, so equal data give byte-equal files and stable hashes, which
-- lua-cjson does not promise) and lua-cjson for decoding.
local M = {}

local function encode(v, out, indent, depth, seen)
  local t = type(v)
  if t == "nil" then
    out[#out + 1] = "null"
  elseif t == "boolean" then
    out[#out + 1] = v and "true" or "false"
  elseif t == "number" then
    if v ~= v or v == math.huge or v == -math.huge then
      out[#out + 1] = "null"
    elseif math.type(v) == "integer" then
      out[#out + 1] = string.format("%d", v)
    else
      out[#out + 1] = string.format("%.17g", v)
    end
  elseif t == "string" then
    out[#out + 1] = '"' .. v:gsub('[%c"\\]', function(c)
      local esc = { ['"'] = '\\"', ["\\"] = "\\\\", ["\n"] = "\\n", ["\t"] = "\\t", ["\r"] = "\\r" }
      return esc[c] or string.format("\\u%04x", c:byte())
    end) .. '"'
  elseif t == "table" then
    if seen[v] then error("json: cannot encode a table that contains itself", 0) end
    seen[v] = true
    local nl = indent and ("\n" .. string.rep(indent, depth + 1)) or ""
    local close = indent and ("\n" .. string.rep(indent, depth)) or ""
    local n = #v
    -- a __len that is not the table's own length (e.g. math.maxinteger) would loop for ever
    if n ~= rawlen(v) then error("json: cannot encode a table whose length (__len) is not its own", 0) end
    if n > 0 or next(v) == nil then
      local flat = true
      for i = 1, n do if type(v[i]) == "table" then flat = false end end
      out[#out + 1] = "["
      for i = 1, n do
        if i > 1 then out[#out + 1] = "," end
        if not flat then out[#out + 1] = nl end
        encode(v[i], out, indent, depth + 1, seen)
      end
      out[#out + 1] = (flat or n == 0) and "]" or (close .. "]")
    else
      local keys = {}
      for k in pairs(v) do
        if type(k) ~= "string" then error("json: object keys must be strings, got " .. type(k), 0) end
        keys[#keys + 1] = k
      end
      table.sort(keys)
      out[#out + 1] = "{"
      for i, k in ipairs(keys) do
        if i > 1 then out[#out + 1] = "," end
        out[#out + 1] = nl
        encode(k, out, indent, depth + 1, seen)
        out[#out + 1] = indent and ": " or ":"
        encode(v[k], out, indent, depth + 1, seen)
      end
      out[#out + 1] = close .. "}"
    end
    seen[v] = nil -- shared, not cyclic, parts are fine
  else
    error("json: cannot encode a " .. t, 0)
  end
end

-- json.encode(v [, pretty]) -> string; pretty indents with two spaces
function M.encode(v, pretty)
  local out = {}
  encode(v, out, pretty and "  " or nil, 0, {})
  return table.concat(out)
end

-- json.decode(s) -> value, or nil, message
function M.decode(s)
  local cjson = require "cjson.safe"
  local v, err = cjson.decode(s)
  if v == nil then return nil, err end
  return v
end

return M
