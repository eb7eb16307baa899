-- Validation of parameter tables (from YAML or Lua) against a template's schema:
-- types, units to SI, ranges, defaults, and one-line problems with file:line:col.
local core = require "nanostage.core"
local api = require "nanostage.api"

local M = {}

-- quantity kinds: SI unit and an example a user can copy
local KINDS = {
  length        = { "m",          "5 mm" },
  mass          = { "kg",         "12 kg" },
  time          = { "s",          "10 ms" },
  frequency     = { "Hz",         "100 Hz" },
  velocity      = { "m/s",        "250 mm/s" },
  acceleration  = { "m/s2",       "10 m/s2" },
  jerk          = { "m/s3",       "1000 m/s3" },
  force         = { "N",          "100 N" },
  moment        = { "N.m",        "2 N.m" },
  stiffness     = { "N/m",        "30 N/um" },
  damping       = { "N.s/m",      "500 N.s/m" },
  rot_stiffness = { "N.m/rad",    "1e4 N.m/rad" },
  rot_damping   = { "N.m.s/rad",  "10 N.m.s/rad" },
  pressure      = { "Pa",         "5 bar" },
  inertia       = { "kg.m2",      "0.5 kg.m2" },
  angle         = { "rad",        "10 urad" },
  viscosity     = { "Pa.s",       "1.81e-5 Pa.s" },
  temperature   = { "K",          "20 degC" },
  area          = { "m2",         "4 cm2" },
  volume        = { "m3",         "2 L" },
  dimensionless = { "1",          "0.5" },
}
M.kinds = KINDS

local PLAIN = { number = true, integer = true, boolean = true, string = true, file = true,
                enum = true, table = true, list = true }

-- the data files library files named (type "file", from YAML): path -> true.
-- A template's description may read only these (template.check_files).
local named_files = {}

-- schema.named_file(path) -> true when a library file named the data file
-- path (a "file" entry, resolved against that file's directory)
function M.named_file(path) return named_files[path] == true end

-- the SI unit string of a type ("m" for "length"), or nil for non-quantities
function M.unit_of(t)
  local k = KINDS[t]
  return k and k[1] or nil
end

local function article(word)
  return (word:match "^[aeiou]" and "an " or "a ") .. word
end

local function kind_label(t)
  if t == "dimensionless" then return "dimensionless number" end
  return (t:gsub("^rot_", "rotational "))
end

-- the type name of an entry, checked
local function type_of(entry, path)
  local where = path ~= "" and api.excerpt(path) or "(root)" -- a bounded quote of a path built from any keys
  if type(entry) ~= "table" or type(entry[1]) ~= "string" then
    error(("schema error at '%s': an entry must be a table whose first element is a type name"):format(where), 0)
  end
  local t = entry[1]
  if KINDS[t] or PLAIN[t] or t:match "^ref:[%w_]+$" then return t end
  error(("schema error at '%s': unknown type '%s'"):format(where, api.excerpt(t)), 0)
end

-- "a length (e.g. '5 mm')", for "expected ..."
local function expected(entry)
  local t = entry[1]
  if entry.n and t ~= "list" then
    return ("a list of %d %s values"):format(entry.n, t)
  end
  if KINDS[t] then
    if t == "dimensionless" then return "a dimensionless number (e.g. 0.5 or '2 %')" end
    return ("%s (e.g. '%s')"):format(article(kind_label(t)), KINDS[t][2])
  elseif t == "number" then return "a number"
  elseif t == "integer" then return "an integer"
  elseif t == "boolean" then return "true or false"
  elseif t == "string" then return "a string"
  elseif t == "file" then return "a file name (relative to the YAML file, or absolute)"
  elseif t == "enum" then
    local v = {}
    for i, x in ipairs(entry.values or {}) do v[i] = ("'%s'"):format(tostring(x)) end
    return "one of " .. table.concat(v, ", ")
  elseif t == "table" then return "a mapping"
  elseif t == "list" then
    local of = entry.of and (" (each element: " .. expected(entry.of) .. ")") or ""
    return (entry.n and ("a list of %d elements"):format(entry.n) or "a list") .. of
  end
  return "the name of " .. article(t:sub(5))
end

-- "mass, e.g. '12 kg'", for "missing required key ..."
local function hint(entry)
  local t = entry[1]
  if KINDS[t] and not entry.n then return ("%s, e.g. '%s'"):format(kind_label(t), KINDS[t][2]) end
  return expected(entry)
end

local function is_null(v) return v == nil or v == core.null end

local function is_list(v)
  if type(v) ~= "table" then return false end
  local n = #v
  for k in pairs(v) do
    if math.type(k) ~= "integer" or k < 1 or k > n then return false end
  end
  return true
end

-- what was found, for "found ..."
local function found(v)
  if v == core.null then return "null" end
  local t = type(v)
  if t == "string" then
    if #v > 40 then v = v:sub(1, 37) .. "..." end
    return ("'%s'"):format(v)
  elseif t == "number" then
    return (v ~= v) and "nan" or tostring(v)
  elseif t == "table" then
    if next(v) == nil then return "an empty table" end
    return is_list(v) and "a list" or "a mapping"
  end
  return tostring(v)
end

-- Levenshtein distance, with early exit when above limit
local function distance(a, b, limit)
  if math.abs(#a - #b) > limit then return limit + 1 end
  local prev = {}
  for j = 0, #b do prev[j] = j end
  for i = 1, #a do
    local cur, best = { [0] = i }, i
    local ca = a:byte(i)
    for j = 1, #b do
      local cost = (ca == b:byte(j)) and 0 or 1
      cur[j] = math.min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
      if cur[j] < best then best = cur[j] end
    end
    if best > limit then return limit + 1 end
    prev = cur
  end
  return prev[#b]
end

-- the closest of candidates to word (edit distance <= 2 or a prefix match), or nil
function M.suggest(word, candidates)
  api.arg("schema.suggest", 2, "candidates", candidates, api.list_of("a list of names", "string"))
  if type(word) ~= "string" then return nil end
  local best, bestd
  local lw = word:lower()
  for _, c in ipairs(candidates) do
    local lc = c:lower()
    local d = distance(lw, lc, 2)
    if d > 2 and #lw >= 3 and (lc:sub(1, #lw) == lw or lw:sub(1, #lc) == lc) then d = 2.5 end
    if d <= 2.5 and (not bestd or d < bestd or (d == bestd and c < best)) then best, bestd = c, d end
  end
  return best
end

local function sorted_keys(t)
  local ks = {}
  for k in pairs(t) do ks[#ks + 1] = k end
  table.sort(ks, function(a, b)
    local ta, tb = type(a), type(b)
    if ta ~= tb then return ta < tb end
    if ta == "string" or ta == "number" then return a < b end
    return tostring(a) < tostring(b)
  end)
  return ks
end

local function fmt_si(x)
  if math.type(x) == "integer" then return tostring(x) end
  return ("%.6g"):format(x)
end

-- validation state: problems collected, positions looked up in marks
local V = {}
V.__index = V

-- "FILE:LINE:COL: " for the key or value at parent[key], or the file alone
function V:pos(parent, key, of_key)
  local file = self.file
  local pm = self.marks and parent ~= nil and self.marks[parent]
  local m = pm and pm[key]
  if m then
    local line, col = m.line, m.col
    if not of_key and m.vline then line, col = m.vline, m.vcol end
    return ("%s:%d:%d: "):format(m.file or file or "?", line, col), m.file or file, line, col
  end
  return file and (file .. ": ") or "", file
end

function V:add(parent, key, path, msg, of_key)
  local p = path ~= "" and (path .. ": ") or ""
  local where, file, line, col = self:pos(parent, key, of_key)
  local n = #self.problems + 1
  self.problems[n] = where .. p .. msg
  self.order[n] = { file or "", line or 0, col or 0, n }
end

-- sorts the problems by file, line and column, keeping the order of ties
function V:sorted()
  local idx = {}
  for i = 1, #self.problems do idx[i] = i end
  local o = self.order
  table.sort(idx, function(a, b)
    local x, y = o[a], o[b]
    if x[1] ~= y[1] then return x[1] < y[1] end
    if x[2] ~= y[2] then return x[2] < y[2] end
    if x[3] ~= y[3] then return x[3] < y[3] end
    return x[4] < y[4]
  end)
  local out = {}
  for i, j in ipairs(idx) do out[i] = self.problems[j] end
  return out
end

local function join(path, key)
  if math.type(key) == "integer" then return ("%s[%d]"):format(path, key) end
  return path == "" and tostring(key) or (path .. "." .. tostring(key))
end

local check

-- range check of an SI number; returns true when inside
local function in_range(entry, x)
  local r = entry.range
  if not r then return true end
  local lo, hi = r[1] or r.lo, r[2] or r.hi
  local open = entry.open
  local olo = open == true or open == "lo"
  local ohi = open == true or open == "hi"
  if lo and (olo and x <= lo or not olo and x < lo) then return false end
  if hi and (ohi and x >= hi or not ohi and x > hi) then return false end
  return true
end

local function range_text(entry)
  local r = entry.range
  local lo, hi = r[1] or r.lo, r[2] or r.hi
  local open = entry.open
  local l = (open == true or open == "lo") and "(" or "["
  local h = (open == true or open == "hi") and ")" or "]"
  local unit = KINDS[entry[1]] and entry[1] ~= "dimensionless" and (" " .. KINDS[entry[1]][1]) or ""
  return ("%s%s, %s%s%s"):format(l, lo and fmt_si(lo) or "-inf", hi and fmt_si(hi) or "inf", h, unit)
end

-- checks a number against finiteness and range; returns it or nil
function V:number(entry, v, parent, key, path, what)
  if v ~= v or v == math.huge or v == -math.huge then
    self:add(parent, key, path, ("expected a finite number, found %s"):format(found(v)))
    return nil
  end
  if not in_range(entry, v) then
    local unit = KINDS[entry[1]] and entry[1] ~= "dimensionless" and (" " .. KINDS[entry[1]][1]) or ""
    local shown = fmt_si(v) .. unit
    if type(what) == "string" and what ~= shown then shown = shown .. (" (%s)"):format(found(what)) end
    self:add(parent, key, path, ("expected %s in %s, found %s")
             :format(article(entry[1] == "integer" and "integer" or
                             entry[1] == "number" and "number" or kind_label(entry[1])),
                     range_text(entry), shown))
    return nil
  end
  return v
end

-- a quantity: unit string -> SI. A bare number is refused from YAML (5 what?);
-- from a script it is taken as SI only where SI is the unit engineers write
-- for that quantity (kg, N, Hz: the kind's example unit), and refused where
-- it is ambiguous (a length: `set("drive.y.dx", 5)` would be 5 m, not 5 mm);
-- zero, dimensionless numbers and a template's own values (source
-- "template") are always SI
function V:quantity(entry, v, parent, key, path)
  local t = entry[1]
  local unit = KINDS[t][1]
  if type(v) == "number" then
    local usual = KINDS[t][2]:match "%S+$"
    local bare_ok = self.source == "template" or (self.source == "lua" and usual == unit)
    if not bare_ok and t ~= "dimensionless" and v ~= 0 and v == v and math.abs(v) ~= math.huge then
      local hint = usual ~= unit and ("'%s %s', or '%s %s' if SI is meant"):format(fmt_si(v), usual, fmt_si(v), unit)
                   or ("'%s %s' if SI is meant"):format(fmt_si(v), unit)
      self:add(parent, key, path, ("expected %s with a unit, found %s (a bare number; write %s)")
               :format(article(kind_label(t)), found(v), hint))
      return nil
    end
    return self:number(entry, v, parent, key, path)
  elseif type(v) == "string" then
    local x, err = core.units_to_si(v, unit)
    if not x then
      self:add(parent, key, path, ("expected %s, found %s: %s"):format(expected(entry), found(v), err))
      return nil
    end
    return self:number(entry, x, parent, key, path, v)
  end
  self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
  return nil
end

-- validates the elements of a list value against elem; returns the new list or nil
function V:list(entry, elem, v, parent, key, path)
  if type(v) ~= "table" or not is_list(v) then
    self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
    return nil
  end
  if entry.n and #v ~= entry.n then
    self:add(parent, key, path, ("expected %s, found a list of %d"):format(expected(entry), #v))
    return nil
  end
  local out = {}
  for i = 1, #v do out[i] = check(self, elem, v[i], v, i, join(path, i)) end
  return out
end

-- validates the mapping v against a fields table; returns the new table
function V:fields(fields, v, parent, key, path, allow)
  if type(v) ~= "table" or (next(v) ~= nil and is_list(v)) then
    self:add(parent, key, path, ("expected a mapping, found %s"):format(found(v)))
    return nil
  end
  local out, names = {}, {}
  for _, name in ipairs(sorted_keys(fields)) do
    names[#names + 1] = name
    local entry = fields[name]
    local sub = join(path, name)
    type_of(entry, sub)
    local x = v[name]
    if is_null(x) then
      if entry.required then
        if x == nil then
          self:add(v, 0, path, ("missing required key '%s' (%s)"):format(name, hint(entry)))
        else
          self:add(v, name, sub, ("expected %s, found null"):format(expected(entry)))
        end
      elseif entry.default ~= nil then
        local saved_marks, saved_source, saved_file = self.marks, self.source, self.file
        self.marks, self.source, self.file = nil, "template", nil
        out[name] = check(self, entry, entry.default, nil, nil, sub .. " (default)")
        self.marks, self.source, self.file = saved_marks, saved_source, saved_file
      elseif entry[1] == "table" and entry.fields and not entry.optional then
        out[name] = self:fields(entry.fields, {}, v, name, sub)
      end
    else
      out[name] = check(self, entry, x, v, name, sub)
    end
  end
  for _, k in ipairs(sorted_keys(v)) do
    if fields[k] == nil then
      if allow and allow[k] then
        out[k] = v[k]
      else
        local absent = {}
        for _, name in ipairs(names) do
          if is_null(v[name]) then absent[#absent + 1] = name end
        end
        local s = M.suggest(k, absent) or M.suggest(k, names)
        local dym = s and (" (did you mean '%s'?)"):format(s) or ""
        self:add(v, k, path, ("unknown key '%s'%s"):format(tostring(k), dym), true)
      end
    end
  end
  return out
end

-- validates one value against one entry; returns the converted value or nil
check = function(self, entry, v, parent, key, path)
  local t = type_of(entry, path)
  if v == core.null then
    self:add(parent, key, path, ("expected %s, found null"):format(expected(entry)))
    return nil
  end
  if entry.n and t ~= "list" then
    local elem = {}
    for k, x in pairs(entry) do if k ~= "n" and k ~= "default" then elem[k] = x end end
    return self:list(entry, elem, v, parent, key, path)
  end
  if KINDS[t] then
    return self:quantity(entry, v, parent, key, path)
  elseif t == "number" or t == "integer" then
    if type(v) ~= "number" then
      self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
      return nil
    end
    if t == "integer" then
      local i = math.tointeger(v)
      if not i then
        self:add(parent, key, path, ("expected an integer, found %s"):format(found(v)))
        return nil
      end
      v = i
    end
    return self:number(entry, v, parent, key, path)
  elseif t == "boolean" then
    if type(v) ~= "boolean" then
      self:add(parent, key, path, ("expected true or false, found %s"):format(found(v)))
      return nil
    end
    return v
  elseif t == "string" then
    if type(v) ~= "string" then
      self:add(parent, key, path, ("expected a string, found %s"):format(found(v)))
      return nil
    end
    return v
  elseif t == "file" then
    if type(v) ~= "string" or v == "" then
      self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
      return nil
    end
    if self.source ~= "yaml" then return v end -- only a library file names a data file
    local _, file = self:pos(parent, key)
    local dir = v:sub(1, 1) ~= "/" and file and file:match "^(.*)/[^/]*$"
    if dir then v = dir .. "/" .. v end
    named_files[v] = true
    return v
  elseif t == "enum" then
    for _, x in ipairs(entry.values or {}) do
      if v == x then return v end
    end
    local names = {}
    for i, x in ipairs(entry.values or {}) do names[i] = tostring(x) end
    local s = M.suggest(type(v) == "string" and v or nil, names)
    local dym = s and (" (did you mean '%s'?)"):format(s) or ""
    self:add(parent, key, path, ("expected %s, found %s%s"):format(expected(entry), found(v), dym))
    return nil
  elseif t == "table" then
    if entry.fields then return self:fields(entry.fields, v, parent, key, path) end
    if type(v) ~= "table" then
      self:add(parent, key, path, ("expected a mapping, found %s"):format(found(v)))
      return nil
    end
    return v
  elseif t == "list" then
    if entry.of then return self:list(entry, entry.of, v, parent, key, path) end
    if type(v) ~= "table" or not is_list(v) then
      self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
      return nil
    end
    return v
  end
  -- ref:<kind>
  local kind = t:sub(5)
  if self.resolve and (type(v) == "string" or type(v) == "table") then
    local r, err = self.resolve(kind, v, path)
    if not r then
      self:add(parent, key, path, err or ("unknown %s %s"):format(kind, found(v)))
      return nil
    end
    return r == true and v or r
  end
  if type(v) ~= "string" then
    self:add(parent, key, path, ("expected %s, found %s"):format(expected(entry), found(v)))
    return nil
  end
  return v
end

-- schema.validate(value, schema, opts) -> result, problems
-- schema: a fields table {name = entry, ...} (value must be a mapping) or one
-- entry {"<type>", ...}. opts (all optional): source = "yaml" | "lua" |
-- "template" (a template's own values: bare numbers are SI; default "yaml"
-- when marks are given, else "lua"); file or where: the name used in
-- positions; marks: from core.load_yaml; resolve(kind, name, path) -> true |
-- replacement | nil, message, for ref:<kind>; allow = {key = true} keys passed
-- through unchecked; path: a prefix for key paths. result: a new table with
-- defaults filled and quantities in SI (partial when there are problems);
-- problems: a list of one-line messages, empty when the value is valid.
function M.validate(value, schema, opts)
  api.arg("schema.validate", 2, "schema", schema, "table")
  opts = api.arg("schema.validate", 3, "opts", opts, "table", true) or {}
  local marks = opts.marks
  local self = setmetatable({
    problems = {},
    order = {},
    marks = marks,
    file = opts.file or opts.where or (marks and marks.file),
    source = opts.source or (marks and "yaml" or "lua"),
    resolve = opts.resolve,
  }, V)
  local path = opts.path or ""
  local result
  if type(schema[1]) == "string" then
    result = check(self, schema, value, nil, nil, path)
  else
    result = self:fields(schema, value, nil, nil, path, opts.allow)
  end
  return result, self:sorted()
end

-- schema.describe(schema) -> rows {path, type, unit, default, range, doc,
-- required, values}, sorted by path; nested tables and lists of tables add
-- "a.b" and "a[].b" rows.
function M.describe(schema, prefix, rows)
  api.arg("schema.describe", 1, "schema", schema, "table")
  api.arg("schema.describe", 2, "prefix", prefix, "string", true)
  api.arg("schema.describe", 3, "rows", rows, "table", true)
  rows = rows or {}
  prefix = prefix or ""
  if type(schema[1]) == "string" then schema = { [""] = schema } end
  for _, name in ipairs(sorted_keys(schema)) do
    local e = schema[name]
    local path = prefix == "" and name or (name == "" and prefix or prefix .. "." .. name)
    local t = type_of(e, path)
    local range
    if e.range then range = { e.range[1] or e.range.lo, e.range[2] or e.range.hi, open = e.open } end
    rows[#rows + 1] = {
      path = path, type = t, unit = M.unit_of(t), default = e.default, range = range,
      doc = e.doc, required = e.required or nil, values = e.values, n = e.n,
    }
    if t == "table" and e.fields then M.describe(e.fields, path, rows) end
    if t == "list" and e.of and e.of[1] == "table" and e.of.fields then
      M.describe(e.of.fields, path .. "[]", rows)
    end
  end
  return rows
end

return M
