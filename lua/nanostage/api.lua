-- The contract checks of the package's public functions: arguments of the
-- wrong type are answered with a message naming the function and the
-- argument, methods called on something else than their object say so, and
-- a message quotes at most a bounded excerpt of any input.
local M = {}

M.EXCERPT = 1024 -- bytes of an input a message quotes (a long path stays whole)

-- excerpt(v) -> v as text, cut to EXCERPT characters ("... (N bytes)")
function M.excerpt(v)
  local s = type(v) == "string" and v or tostring(v)
  if #s <= M.EXCERPT then return s end
  return ("%s... (%d bytes)"):format(s:sub(1, M.EXCERPT), #s)
end

local function describe(v)
  if type(v) == "string" then return ("the string '%s'"):format(M.excerpt(v)) end
  return type(v)
end

local TYPE_NAMES = { table = "a table", string = "a string", number = "a number", boolean = "a boolean",
                     ["function"] = "a function" }

-- is(what, test) -> a kind of value for arg: v passes when test(v) is true;
-- a message says "expected WHAT"
function M.is(what, test) return { what = what, test = test } end

-- record(what, fields) -> the kind "a table whose field k has type fields[k]"
function M.record(what, fields)
  return M.is(what, function(v)
    if type(v) ~= "table" then return false end
    for k, t in pairs(fields) do if type(v[k]) ~= t then return false end end
    return true
  end)
end

-- list_of(what, want) -> the kind "a list (its elements 1 .. #v, no holes)
-- whose elements are of kind want"
function M.list_of(what, want)
  return M.is(what, function(v)
    if type(v) ~= "table" then return false end
    local n = 0
    for _, x in ipairs(v) do
      if not (type(want) == "table" and want.test(x) or type(x) == want) then return false end
      n = n + 1
    end
    return n == #v
  end)
end

-- arg(fname, i, name, v, want[, optional]) -> v: raises "fname: bad argument
-- #i 'name' (expected WANT, got ...)" unless v is of kind want (a type name,
-- or from is / record / list_of), or v is nil and optional; at the caller's caller
function M.arg(fname, i, name, v, want, optional)
  if optional and v == nil then return v end
  if type(want) == "table" then
    if want.test(v) then return v end
  elseif type(v) == want then
    return v
  end
  error(("%s: bad argument #%d '%s' (expected %s%s, got %s)"):format(fname, i, name,
    optional and "nil or " or "", type(want) == "table" and want.what or TYPE_NAMES[want] or want, describe(v)), 3)
end

-- options(fname, opts, allowed) -> opts or {}: opts must be nil or a table
-- whose keys are all in the list allowed
function M.options(fname, opts, allowed)
  if opts == nil then return {} end
  if type(opts) ~= "table" then
    error(("%s: expected a table of options, got %s"):format(fname, describe(opts)), 3)
  end
  for k in pairs(opts) do
    local known = false
    for _, a in ipairs(allowed) do if a == k then known = true break end end
    if not known then
      error(("%s: unknown option '%s' (options: %s)"):format(fname, M.excerpt(k), table.concat(allowed, ", ")), 3)
    end
  end
  return opts
end

-- methods(class, what): every function of the method table class (whose
-- objects have class as their metatable) first checks its object, so
-- `obj.method(x)` says "what:method: called on ... (use obj:method(...))"
function M.methods(class, what)
  for name, f in pairs(class) do
    if type(f) == "function" and not name:match "^__" then
      class[name] = function(self, ...)
        if getmetatable(self) ~= class then
          error(("%s:%s: called on %s, not on a %s (use %s:%s(...))"):format(what, name, describe(self),
            what, what, name), 2)
        end
        return f(self, ...)
      end
    end
  end
end

return M
