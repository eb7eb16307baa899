-- The Lua package is layered: no module requires, directly or through
-- others, a module that requires it back (docs/DESIGN_NOTES.md, "The Lua
-- package"). Every require call of every lua/nanostage/*.lua counts, at the
-- top of the file or inside a function (a lazy require is a dependency too);
-- require calls inside comments do not.
local core = require "nanostage.core"
local check = require "check"

local dir = "../../lua/nanostage" -- the test runs in tests/lua

-- the text of a Lua file without its comments (strings kept, so a require's
-- argument survives; a "--" inside a string is not a comment)
local function strip_comments(src)
  local out, i, n = {}, 1, #src
  while i <= n do
    local c = src:sub(i, i)
    if c == "-" and src:sub(i + 1, i + 1) == "-" then
      local eq = src:match("^%[(=*)%[", i + 2)
      if eq then
        local _, e = src:find("]" .. eq .. "]", i, true)
        i = (e or n) + 1
      else
        local e = src:find("\n", i, true)
        i = e or n + 1
      end
    elseif c == '"' or c == "'" then
      local j = i + 1
      while j <= n and src:sub(j, j) ~= c do
        if src:sub(j, j) == "\\" then j = j + 1 end
        j = j + 1
      end
      out[#out + 1] = src:sub(i, j)
      i = j + 1
    elseif c == "[" and src:match("^%[=*%[", i) then
      local eq = src:match("^%[(=*)%[", i)
      local _, e = src:find("]" .. eq .. "]", i, true)
      out[#out + 1] = src:sub(i, e or n)
      i = (e or n) + 1
    else
      out[#out + 1] = c
      i = i + 1
    end
  end
  return table.concat(out)
end

-- the modules a source requires: {name = true}
local function requires(src)
  local out = {}
  local code = strip_comments(src)
  for name in code:gmatch "require%s*%(?%s*[\"']([%w_.]+)[\"']" do out[name] = true end
  return out
end

-- the first cycle of graph {module = {module = true}} as a list a, b, ..., a (nil if none)
local function find_cycle(graph)
  local state, stack = {}, {}
  local function visit(v)
    state[v] = "open"
    stack[#stack + 1] = v
    local next_ = {}
    for w in pairs(graph[v] or {}) do next_[#next_ + 1] = w end
    table.sort(next_)
    for _, w in ipairs(next_) do
      if state[w] == "open" then
        local cyc, on = {}, false
        for _, s in ipairs(stack) do
          if s == w then on = true end
          if on then cyc[#cyc + 1] = s end
        end
        cyc[#cyc + 1] = w
        return cyc
      elseif not state[w] then
        local c = visit(w)
        if c then return c end
      end
    end
    stack[#stack] = nil
    state[v] = "done"
  end
  local names = {}
  for v in pairs(graph) do names[#names + 1] = v end
  table.sort(names)
  for _, v in ipairs(names) do
    if not state[v] then
      local c = visit(v)
      if c then return c end
    end
  end
end

-- the parser and the cycle finder on known text and graphs
local r = requires [==[
local a = require "nanostage.a"          -- require "nanostage.fake1"
local function f() return require("nanostage.b").x end
--[[ require "nanostage.fake2" ]]
local s = "-- not a comment"; local c = require 'nanostage.c'
--[=[ a long comment
require "nanostage.fake3" ]=]
local d = require"nanostage.d"
]==]
check.eq(r["nanostage.a"] and r["nanostage.b"] and r["nanostage.c"] and r["nanostage.d"], true, "requires found")
check.eq(r["nanostage.fake1"] or r["nanostage.fake2"] or r["nanostage.fake3"], nil, "requires in comments ignored")
check.eq(find_cycle { a = { b = true }, b = { c = true }, c = {} }, nil, "no cycle in a chain")
check.eq(table.concat(find_cycle { a = { b = true }, b = { c = true }, c = { a = true } }, " -> "), "a -> b -> c -> a",
  "a cycle found")

-- the package's graph
local graph, files = {}, 0
for _, f in ipairs(core.fs_list(dir)) do
  local base = f:match "^(.+)%.lua$"
  if base then
    local fh = assert(io.open(dir .. "/" .. f))
    local src = fh:read "a"
    fh:close()
    local name = base == "init" and "nanostage" or ("nanostage." .. base)
    graph[name] = {}
    for req in pairs(requires(src)) do
      -- nanostage.core and its parts are the C module: no Lua dependencies
      if (req == "nanostage" or req:match "^nanostage%.") and not req:match "^nanostage%.core" then
        graph[name][req] = true
      end
    end
    files = files + 1
  end
end
check.ok(files >= 20, ("the package's modules found (%d)"):format(files))
for name, deps in pairs(graph) do
  for d in pairs(deps) do
    -- nanostage.templates.<name> is the sandbox's name for a template, not a module file
    if not d:match "^nanostage%.templates%." then check.ok(graph[d] ~= nil, name .. " requires an existing module " .. d) end
  end
end
-- lazy requires inside functions are edges (stage:simulate requires run)
check.ok(graph["nanostage.stage"]["nanostage.run"], "a require inside a function is an edge")

local cyc = find_cycle(graph)
check.ok(cyc == nil, "no require cycle in the package" .. (cyc and (": " .. table.concat(cyc, " -> ")) or ""))

-- the layers of docs/DESIGN_NOTES.md: the analysis layer needs only the C
-- module and the contract checks, which need nothing
for d in pairs(graph["nanostage.api"]) do check.ok(false, "nanostage.api requires " .. d) end
for d in pairs(graph["nanostage.analysis"]) do
  check.ok(d == "nanostage.api", "nanostage.analysis requires " .. d)
end
for _, m in ipairs { "nanostage.run", "nanostage.sweep", "nanostage.trend", "nanostage.plot" } do
  check.ok(not graph[m]["nanostage.study"], m .. " does not require the study helpers")
end

check.done "test_require_graph"
