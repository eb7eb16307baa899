-- The YAML component library: finds components on the search path, resolves
-- `base:` inheritance, and validates them against their kind's schema.
local core = require "nanostage.core"
local schema = require "nanostage.schema"
local api = require "nanostage.api"

local M = {}

-- kinds the framework knows about, whether or not a schema is registered yet
M.known_kinds = { "bearing", "interferometer", "motor", "isolator", "guide", "trajectory",
                  "environment", "stage", "servo", "flatness", "material", "tolerances" }

-- keys every component may have besides its kind's parameters
local RESERVED = { kind = true, name = true, base = true, source = true, sources = true }
M.reserved = RESERVED

local MAX_TREE_DEPTH = 32 -- directory levels below a search-path entry

local state = { extra = {}, kinds = {}, checks = {}, index = nil, problems = nil, dirs = nil,
                bundled = true, env = true }

-- read through this field so that tests can substitute the environment
M.getenv = os.getenv

-- installation() -> {prefix, lua, lua_c, root}: the installation this package
-- was loaded from, <prefix>/share/lua/5.4/nanostage/ (the nanostage host puts
-- its own prefix first on package.path; a stock lua5.4 finds the package on
-- LUA_PATH or its default paths): lua and lua_c are the directories for
-- LUA_PATH and LUA_CPATH, root the framework's root (templates/, library/,
-- examples/). The one home of this lookup; the layout is core.layout
-- (docs/INSTALL.md).
function M.installation()
  local src = debug.getinfo(1, "S").source
  local lua = src:sub(1, 1) == "@" and ("/" .. src:sub(2)):match "^(.*)/nanostage/[^/]*$"
  local prefix = lua and lua:sub(1, -#core.layout.lua - 2)
  if not prefix or lua:sub(-#core.layout.lua - 1) ~= "/" .. core.layout.lua then
    error(("nanostage: the package was loaded from %s, not from an installation's %s "
      .. "(install it, or use the paths `nanostage env` prints)"):format(src:sub(2), core.layout.lua), 0)
  end
  prefix = prefix:sub(2)
  if prefix == "" then prefix = src:sub(2, 2) == "/" and "/" or "." end
  local function at(rel) return (prefix == "/" and "" or prefix) .. "/" .. rel end
  return { prefix = prefix, lua = at(core.layout.lua), lua_c = at(core.layout.lua_c), root = at(core.layout.data) }
end

-- the framework's root directory (installation().root)
function M.root() return M.installation().root end
local root = M.root

-- the search path, in priority order (later overrides earlier)
function M.search_path()
  local dirs = {}
  if state.bundled then dirs[1] = root() .. "/library" end
  local env = state.env and M.getenv "NANOSTAGE_PATH"
  if env then
    for d in env:gmatch "[^:]+" do dirs[#dirs + 1] = d end
  end
  for _, d in ipairs(state.extra) do dirs[#dirs + 1] = d end
  return dirs
end

-- library.reset([opts]): forgets the index and the directories added with
-- add_path (registered kinds stay). opts.bundled = false leaves the bundled
-- library out of the search path, opts.env = false ignores NANOSTAGE_PATH.
function M.reset(opts)
  opts = api.options("library.reset", opts, { "bundled", "env" })
  state.extra, state.index, state.problems = {}, nil, nil
  state.bundled = opts.bundled ~= false
  state.env = opts.env ~= false
end

-- library.add_path(dir): appends dir to the search path (highest priority so
-- far); raises an error if dir is not a directory.
function M.add_path(dir)
  if type(dir) ~= "string" then error("library.add_path: expected a directory name", 2) end
  if not core.fs_isdir(dir) then
    error(("library.add_path: '%s' is not a directory"):format(api.excerpt(dir)), 2)
  end
  state.extra[#state.extra + 1] = dir
  state.index, state.problems = nil, nil
end

-- library.register_kind(kind, schema_fn[, check_fn]): schema_fn(raw) returns
-- the schema a component of that kind is validated against, or nil,
-- message[, key] when raw cannot be validated (key: the offending top-level
-- key, for the position); a plain schema table is also accepted. check_fn(v)
-- runs on a valid component v (SI, defaults filled) for what one field's
-- schema cannot say (orders, lengths, ranges set by other fields): it returns
-- a list of {path, message}, path a list of keys into the component.
function M.register_kind(kind, schema_fn, check_fn)
  if type(kind) ~= "string" then error("library.register_kind: kind must be a string", 2) end
  local t = type(schema_fn)
  if t ~= "function" and t ~= "table" then
    error("library.register_kind: expected a schema function or table", 2)
  end
  state.kinds[kind] = schema_fn
  state.checks[kind] = check_fn
end

-- set by nanostage.template: registers the templates' kinds, run once, on
-- the first load or check (so library.load works without a stage first); a
-- kind registered before keeps its schema and check
M.kinds_provider = nil
local function ensure_kinds()
  if not state.kinds_provided and M.kinds_provider then
    state.kinds_provided = true
    local before = {}
    for k, v in pairs(state.kinds) do before[k] = { v, state.checks[k] } end
    M.kinds_provider()
    for k, v in pairs(before) do state.kinds[k], state.checks[k] = v[1], v[2] end
  end
end

local function is_yaml(name) return name:match "%.ya?ml$" ~= nil end

-- appends every YAML file under path (a file or a directory) to files; each
-- directory is listed once (seen: its real path), so symlink loops end
local function walk(path, files, depth, problems, seen)
  if not core.fs_isdir(path) then
    if core.fs_exists(path) then files[#files + 1] = path
    else problems[#problems + 1] = ("%s: no such file or directory"):format(path) end
    return
  end
  seen = seen or {}
  local real = core.fs_realpath(path)
  if real then
    if seen[real] then return end
    seen[real] = true
  end
  if depth > MAX_TREE_DEPTH then
    problems[#problems + 1] = ("%s: directories nested deeper than %d levels"):format(path, MAX_TREE_DEPTH)
    return
  end
  local names, err = core.fs_list(path)
  if not names then problems[#problems + 1] = err return end
  for _, n in ipairs(names) do
    if n:sub(1, 1) ~= "." then
      local p = path .. "/" .. n
      if core.fs_isdir(p) then walk(p, files, depth + 1, problems, seen)
      elseif is_yaml(n) then files[#files + 1] = p end
    end
  end
end

-- "FILE:LINE:COL" of a key's value (or the key itself) in a loaded document
local function pos(file, marks, tbl, key, of_key)
  local m = marks and marks[tbl] and marks[tbl][key]
  if not m then return file end
  if of_key or not m.vline then return ("%s:%d:%d"):format(file, m.line, m.col) end
  return ("%s:%d:%d"):format(file, m.vline, m.vcol)
end

-- loads one file as a component entry, or returns nil, problem
local function read_entry(file, tree)
  local doc, marks = core.load_yaml(file)
  if not doc then return nil, marks end
  if type(doc) ~= "table" or (next(doc) ~= nil and #doc > 0) then
    return nil, ("%s:1:1: expected a mapping with 'kind' and 'name' at the top level"):format(file)
  end
  local m0 = marks[doc] and marks[doc][0]
  local at = m0 and ("%s:%d:%d"):format(file, m0.line, m0.col) or file
  for _, key in ipairs { "kind", "name" } do
    local v = doc[key]
    if v == nil then
      return nil, ("%s: missing required key '%s' (every library file has a kind and a name)"):format(at, key)
    end
    if type(v) ~= "string" or v == "" then
      return nil, ("%s: %s: expected a non-empty string, found %s"):format(pos(file, marks, doc, key),
                   key, type(v) == "string" and "''" or tostring(v))
    end
  end
  if doc.base ~= nil and type(doc.base) ~= "string" then
    return nil, ("%s: base: expected the name of another %s"):format(pos(file, marks, doc, "base"), doc.kind)
  end
  -- every mark learns its file, so merged tables can mix files
  for t, mt in pairs(marks) do
    if type(t) == "table" then
      for _, mk in pairs(mt) do mk.file = file end
    end
  end
  return { kind = doc.kind, name = doc.name, file = file, tree = tree, doc = doc, marks = marks }
end

-- adds entries from the files under each of trees to idx (later trees override)
local function scan_into(idx, problems, trees)
  for _, tree in ipairs(trees) do
    local files = {}
    if core.fs_exists(tree) then walk(tree, files, 0, problems) end
    local here = {}
    for _, file in ipairs(files) do
      local e, err = read_entry(file, tree)
      if not e then
        problems[#problems + 1] = err
      else
        local key = e.kind .. "\0" .. e.name
        local twin = here[key]
        if twin then
          local msg = ("%s: duplicate %s '%s': also defined in %s (names are unique per kind)")
                      :format(pos(file, e.marks, e.doc, "name"), e.kind, e.name,
                              pos(twin.file, twin.marks, twin.doc, "name"))
          problems[#problems + 1] = msg
          twin.conflict = msg
        else
          here[key] = e
          idx[e.kind] = idx[e.kind] or {}
          local prev = idx[e.kind][e.name]
          if prev and prev.file ~= e.file then
            e.overrides = prev
          end
          if not (prev and prev.file == e.file) then idx[e.kind][e.name] = e end
        end
      end
    end
  end
end

local function scan()
  if not state.index then
    local idx, problems = {}, {}
    state.dirs = M.search_path()
    scan_into(idx, problems, state.dirs)
    state.index, state.problems = idx, problems
  end
end

-- library.index() -> {kind -> {name -> entry}}; entry = {kind, name, file,
-- tree, doc, marks, overrides = the entry of an earlier search-path directory
-- it replaces}. Scanned once, until reset/add_path. Raises when a file of the
-- library cannot be read (syntax, encoding, size, no kind or name, a
-- duplicate name): a broken file never leaves a component silently missing or
-- silently replaced by the one it overrides.
function M.index()
  scan()
  if #state.problems > 0 then
    error(("the component library cannot be used until %s fixed or removed:\n%s"):format(
      #state.problems == 1 and "this file is" or "these files are", table.concat(state.problems, "\n")), 0)
  end
  return state.index
end

-- library.problems() -> the files the index could not read, one line each
function M.problems()
  scan()
  return state.problems
end

local function names_of(t)
  local out = {}
  for k in pairs(t or {}) do out[#out + 1] = k end
  table.sort(out)
  return out
end

-- "unknown bearing 'abc' (did you mean 'ab_40mm_5bar'?); searched: ..."
local function unknown_msg(idx, kind, name, dirs)
  local s = schema.suggest(name, names_of(idx[kind]))
  local k = api.excerpt(kind)
  local dym = s and (" (did you mean '%s'?)"):format(s) or (idx[kind] and "" or (" (no %s in the library)"):format(k))
  return ("unknown %s '%s'%s; searched: %s"):format(k, api.excerpt(name), dym, table.concat(dirs, ", "))
end

local function is_list(v)
  if type(v) ~= "table" then return false end
  local n = #v
  for k in pairs(v) do if math.type(k) ~= "integer" or k < 1 or k > n then return false end end
  return n > 0
end

-- a deep copy of v whose marks (with their files) go to out_marks
local function copy(v, marks, out_marks)
  if type(v) ~= "table" then return v end
  local t, m = {}, {}
  local src = marks[v]
  if src then for k, mk in pairs(src) do m[k] = mk end end
  out_marks[t] = m
  for k, x in pairs(v) do t[k] = copy(x, marks, out_marks) end
  return t
end

-- deep-merges the mapping src (with marks) into dst; a null value removes the key
local function merge(dst, src, marks, out_marks, skip)
  local dm = out_marks[dst]
  for k, x in pairs(src) do
    if not (skip and skip[k]) then
      local mk = marks[src] and marks[src][k]
      if x == core.null and not RESERVED[k] then
        dst[k] = nil
      elseif type(x) == "table" and not is_list(x) and type(dst[k]) == "table" and not is_list(dst[k]) then
        merge(dst[k], x, marks, out_marks)
      else
        dst[k] = copy(x, marks, out_marks)
      end
      if mk then dm[k] = mk end
    end
  end
end

local NOT_INHERITED = { name = true, base = true, source = true, sources = true }

-- the merged raw table of an entry, following base: chains
local function merged(idx, e, chain, dirs, out_marks)
  if e.conflict then error(e.conflict, 0) end
  chain[#chain + 1] = e
  if not e.doc.base then return copy(e.doc, e.marks, out_marks) end
  local bname = e.doc.base
  local b = idx[e.kind] and idx[e.kind][bname]
  if bname == e.name then b = e.overrides or e end -- extends the component it overrides
  local where = pos(e.file, e.marks, e.doc, "base")
  if not b then
    error(("%s: base: %s"):format(where, unknown_msg(idx, e.kind, bname, dirs)), 0)
  end
  for _, c in ipairs(chain) do
    if c == b then
      local names = {}
      for i, x in ipairs(chain) do names[i] = x.name end
      names[#names + 1] = b.name
      error(("%s: base: cyclic base chain %s"):format(where, table.concat(names, " -> ")), 0)
    end
  end
  local result = merged(idx, b, chain, dirs, out_marks)
  for k in pairs(NOT_INHERITED) do
    result[k] = nil
    out_marks[result][k] = nil
  end
  out_marks[result][0] = e.marks[e.doc] and e.marks[e.doc][0]
  merge(result, e.doc, e.marks, out_marks)
  return result
end

local function make_marks()
  return setmetatable({}, { __mode = "k" })
end

local function get_from(idx, dirs, kind, name)
  local e = idx[kind] and idx[kind][name]
  if not e then error(unknown_msg(idx, kind, name, dirs), 0) end
  local marks = make_marks()
  local raw = merged(idx, e, {}, dirs, marks)
  local function where(tbl, key)
    local m = marks[tbl] and marks[tbl][key == nil and 0 or key]
    if not m then return nil end
    local line, col = m.vline or m.line, m.vcol or m.col
    return ("%s:%d:%d"):format(m.file or e.file, line, col), m
  end
  return raw, where, marks, e
end

-- library.get(kind, name) -> raw, where, marks, entry. raw: the component with
-- its base chain deep-merged (a new table, units not converted); where(tbl,
-- key) -> "FILE:LINE:COL" of that value in raw (key nil: the table itself);
-- marks: in the format of core.load_yaml, each mark with its file. Raises a
-- Lua error (no position prefix added) for unknown names and bad base chains.
function M.get(kind, name)
  if type(kind) ~= "string" then error("library.get: kind must be a string", 2) end
  local idx = M.index()
  return get_from(idx, state.dirs, kind, name)
end

-- the schema of a kind for a raw component, or nil, message, key (the key
-- whose value made the schema function refuse, for the position)
local function schema_for(kind, raw)
  local fn = state.kinds[kind]
  if fn == nil then return nil end
  if type(fn) == "table" then return fn end
  local ok, s, msg, key = pcall(fn, raw)
  if not ok then return nil, tostring(s) end
  if type(s) ~= "table" then
    return nil, msg or ("the schema function of kind '%s' returned no schema"):format(kind), key
  end
  return s
end

-- library.schema(kind, raw) -> the schema a raw component of that kind is
-- validated against, or nil, message (the kind's templates registered first)
function M.schema(kind, raw)
  ensure_kinds()
  local sch, err = schema_for(kind, raw)
  if not sch then return nil, err or ("no schema registered for kind '%s'"):format(kind) end
  return sch
end

local function resolver(idx, dirs)
  return function(kind, v)
    if type(v) ~= "string" then
      return nil, ("expected the name of %s %s, found %s"):format(
        kind:match "^[aeiou]" and "an" or "a", kind, type(v) == "table" and "a table" or tostring(v))
    end
    if idx[kind] and idx[kind][v] then return true end
    return nil, unknown_msg(idx, kind, v, dirs)
  end
end

-- validates an entry: returns result, problems
local function validate_entry(idx, dirs, e)
  local ok, raw, where, marks = pcall(get_from, idx, dirs, e.kind, e.name)
  if not ok then return nil, { tostring(raw) } end
  local sch, err, key = schema_for(e.kind, raw)
  if not sch then
    if err then
      local where = key and pos(e.file, e.marks, e.doc, key) or e.file
      return nil, { ("%s: %s%s"):format(where, key and (tostring(key) .. ": ") or "", err) }
    end
    return nil, { ("%s: kind: no schema registered for kind '%s'"):format(pos(e.file, e.marks, e.doc, "kind"), e.kind) }
  end
  local v, problems = schema.validate(raw, sch, { marks = marks, file = e.file, source = "yaml",
                                                 allow = RESERVED, resolve = resolver(idx, dirs) })
  local check_fn = state.checks[e.kind]
  if #problems == 0 and check_fn then
    for _, c in ipairs(check_fn(v)) do
      -- the position of the deepest key of the path that the file has
      local tbl, at = raw, nil
      for i, k in ipairs(c[1]) do
        at = where(tbl, k) or at
        if i < #c[1] then tbl = type(tbl) == "table" and tbl[k] or nil end
      end
      -- a key the file does not have: the document's first line
      problems[#problems + 1] = ("%s: %s: %s"):format(at or (e.file .. ":1:1"), table.concat(c[1], "."), c[2])
    end
  end
  return v, problems
end

-- library.load(kind, name) -> the validated component (quantities in SI,
-- defaults filled). Raises a Lua error listing every problem, one per line,
-- each with FILE:LINE:COL.
function M.load(kind, name)
  if type(kind) ~= "string" then error("library.load: kind must be a string", 2) end
  ensure_kinds()
  local idx = M.index()
  local e = idx[kind] and idx[kind][name]
  if not e then error(unknown_msg(idx, kind, name, state.dirs), 0) end
  local result, problems = validate_entry(idx, state.dirs, e)
  if #problems > 0 then error(table.concat(problems, "\n"), 0) end
  return result
end

local function kind_known(kind)
  if state.kinds[kind] then return true end
  for _, k in ipairs(M.known_kinds) do if k == kind then return true end end
  return false
end

local function all_kinds()
  local set, out = {}, {}
  for _, k in ipairs(M.known_kinds) do set[k] = true end
  for k in pairs(state.kinds) do set[k] = true end
  for k in pairs(set) do out[#out + 1] = k end
  table.sort(out)
  return out
end

-- library.check(paths) -> problems: every YAML file under paths (a file or
-- directory name, or a list of them) is read, merged with its base from the
-- search path (or from paths, which take precedence) and validated against its
-- kind's schema; the unreadable files of the search path are problems too.
-- Problems are one-line strings with FILE:LINE:COL. The second result lists
-- the valid entries: {kind, name, file, value, at = "FILE:LINE:COL" of the
-- entry}, for checks beyond the schema (the CLI's `check` compiles every
-- valid stage).
function M.check(paths)
  if type(paths) == "string" then paths = { paths } end
  if type(paths) ~= "table" then error("library.check: expected a path or a list of paths", 2) end
  ensure_kinds()
  local dirs = M.search_path()
  local idx, problems, ignored = {}, {}, {}
  scan_into(idx, ignored, dirs)
  -- the checked files, as one tree on top of the search path
  local files, walk_problems = {}, {}
  for _, p in ipairs(paths) do walk(p, files, 0, walk_problems) end
  for _, m in ipairs(walk_problems) do problems[#problems + 1] = m end
  -- the unreadable files of the search path are problems too (unless checked here)
  local checked_real = {}
  for _, file in ipairs(files) do checked_real[core.fs_realpath(file) or file] = true end
  for _, m in ipairs(ignored) do
    local file = m:match "^(.-):"
    if not (file and checked_real[core.fs_realpath(file) or file]) then problems[#problems + 1] = m end
  end
  local here, checked = {}, {}
  for _, file in ipairs(files) do
    local e, err = read_entry(file, "(checked)")
    if not e then
      problems[#problems + 1] = err
    else
      local key = e.kind .. "\0" .. e.name
      if here[key] then
        problems[#problems + 1] = ("%s: duplicate %s '%s': also defined in %s (names are unique per kind)")
          :format(pos(file, e.marks, e.doc, "name"), e.kind, e.name,
                  pos(here[key].file, here[key].marks, here[key].doc, "name"))
      else
        here[key] = e
        idx[e.kind] = idx[e.kind] or {}
        local prev = idx[e.kind][e.name]
        if prev and prev.file ~= e.file then e.overrides = prev.overrides or prev end
        if prev and prev.file == e.file then e.overrides = prev.overrides end
        idx[e.kind][e.name] = e
        checked[#checked + 1] = e
      end
    end
  end
  local searched, valid = table.move(dirs, 1, #dirs, 1, {}), {}
  for _, p in ipairs(paths) do searched[#searched + 1] = p end
  for _, e in ipairs(checked) do
    if not kind_known(e.kind) then
      local s = schema.suggest(e.kind, all_kinds())
      problems[#problems + 1] = ("%s: kind: unknown kind '%s'%s"):format(pos(e.file, e.marks, e.doc, "kind"),
        e.kind, s and (" (did you mean '%s'?)"):format(s) or (" (known: %s)"):format(table.concat(all_kinds(), ", ")))
    elseif state.kinds[e.kind] then
      local v, ps = validate_entry(idx, searched, e)
      for _, p in ipairs(ps) do problems[#problems + 1] = p end
      if #ps == 0 then
        valid[#valid + 1] = { kind = e.kind, name = e.name, file = e.file, value = v,
                              at = pos(e.file, e.marks, e.doc, "name", true) }
      end
    else
      local ok, err = pcall(get_from, idx, searched, e.kind, e.name)
      if not ok then problems[#problems + 1] = tostring(err) end
    end
  end
  return problems, valid
end

return M
