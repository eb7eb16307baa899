-- Tests of core.load_yaml: scalar resolution, marks, aliases, and every class of bad input.
local core = require "nanostage.core"

local checks, bad_cases = 0, 0

local function fail(msg) error(msg, 2) end

local function eq(got, want, what)
  checks = checks + 1
  if got ~= want then fail(("%s: expected %s, got %s"):format(what, tostring(want), tostring(got))) end
end

-- load_yaml(path) must fail with a one-line message containing every substring
local function rejects(path, ...)
  checks, bad_cases = checks + 1, bad_cases + 1
  local doc, msg = core.load_yaml(path)
  if doc ~= nil then fail(("%s: expected an error, got a document"):format(path)) end
  if type(msg) ~= "string" then fail(path .. ": no message") end
  if msg:find("\n", 1, true) then fail(path .. ": message is not one line: " .. msg) end
  for _, s in ipairs { ... } do
    if not msg:find(s, 1, true) then fail(("%s: message %q lacks %q"):format(path, msg, s)) end
  end
  return msg
end

-- a temporary file holding text; removed by the caller with os.remove
local function temp_file(text)
  local name = os.tmpname()
  local f = assert(io.open(name, "wb"))
  f:write(text)
  f:close()
  return name
end

local temps = {}
local function temp(text)
  local n = temp_file(text)
  temps[#temps + 1] = n
  return n
end

-- scalars and structure
local doc, marks = core.load_yaml "fixtures/yaml/good.yaml"
assert(doc, marks)
eq(doc.name, "tfx_good", "plain string")
eq(doc.gap, "5 um", "quantity stays a string")
eq(math.type(doc.count), "integer", "integer type")
eq(doc.count, 12, "integer")
eq(doc.neg, -3.5, "negative float")
eq(doc.small, 1e-6, "exponent")
eq(doc.big, math.huge, ".inf")
eq(doc.nbig, -math.huge, "-.inf")
eq(doc.nan ~= doc.nan, true, ".nan")
eq(doc.yes, true, "true")
eq(doc.no, false, "false")
eq(doc.nothing, core.null, "null")
eq(doc.tilde, core.null, "~")
eq(doc.empty, core.null, "empty value")
eq(doc.quoted, "12", "quoted number stays a string")
eq(doc.single, "true", "quoted boolean stays a string")
eq(doc.hex, 31, "hex integer")
eq(#doc.list, 3, "flow sequence length")
eq(doc.list[2], 2.5, "flow sequence element")
eq(doc.list[3].a, "b", "mapping in a sequence")
eq(doc.alias, doc.anchor, "alias is a shared reference")
eq(doc.block[2], "two", "block sequence")
eq(doc.nested.deeper.deepest, "3 bar", "nested mapping")
eq(type(core.null), "userdata", "null sentinel type")

-- marks: keys, values, tables, sequence elements
eq(marks.file, "fixtures/yaml/good.yaml", "marks.file")
eq(getmetatable(marks).__mode, "k", "marks are weak-keyed")
local m = marks[doc].gap
eq(m.line, 4, "key line")
eq(m.col, 1, "key col")
eq(m.vline, 4, "value line")
eq(m.vcol, 6, "value col")
eq(marks[doc][0].line, 2, "root table line")
eq(marks[doc.list][3].vcol, 16, "sequence element col")
eq(marks[doc.nested.deeper].deepest.line, 27, "nested key line")
eq(marks[doc.nested.deeper].deepest.col, 5, "nested key col")
eq(marks[doc.nested][0].line, 26, "nested table line")

-- a scalar document and a document marker
local p = temp "--- 42\n"
eq(core.load_yaml(p), 42, "scalar document")

-- bad input: syntax
rejects("fixtures/yaml/syntax.yaml", "fixtures/yaml/syntax.yaml:3:5:", "did not find expected ',' or ']'",
        "while parsing a flow sequence started at 2:7")
rejects("fixtures/yaml/indentation.yaml", "indentation.yaml:2:6:", "mapping values are not allowed")
rejects("fixtures/yaml/unterminated.yaml", "unterminated.yaml:3:1:", "while scanning a quoted scalar started at 2:7")
-- bad input: structure
rejects("fixtures/yaml/duplicate.yaml", "duplicate.yaml:4:1: duplicate key 'name' (first defined at 2:1)")
rejects("fixtures/yaml/nonscalar_key.yaml", "nonscalar_key.yaml:2:3:", "mapping keys must be scalars, found a sequence")
rejects("fixtures/yaml/alias_key.yaml", "alias_key.yaml:2:1:", "found an alias")
rejects("fixtures/yaml/two_documents.yaml", "two_documents.yaml:2:1:", "only one document per file")
rejects("fixtures/yaml/empty.yaml", "empty.yaml:1:1: empty file")
rejects("fixtures/yaml/undefined_alias.yaml", "undefined_alias.yaml:2:7: undefined alias '*nowhere'")
rejects("fixtures/yaml/recursive_alias.yaml", "recursive_alias.yaml:2:14:", "recursive aliases are not allowed")
rejects(temp "{a: 1}: 2\n", ":1:1:", "mapping keys must be scalars, found a mapping")
-- bad input: files
rejects("fixtures/yaml/no_such_file.yaml", "no_such_file.yaml: cannot open: No such file or directory")
rejects("fixtures/yaml", "fixtures/yaml: not a regular file")
-- bad input: encoding
rejects(temp "kind: bearing\nname: a\0b\n", ":2:8:", "control characters are not allowed", "byte 0x00")
rejects(temp "kind: bearing\nname: caf\xe9\n", ":2:10:", "UTF-8")
rejects(temp "kind: bearing\nname: \xff\xfe\n", ":2:7:", "invalid leading UTF-8 octet", "byte 0xFF")

-- limits: nesting (flow and block), alias bomb, size cap
rejects(temp(("["):rep(200000) .. ("]"):rep(200000) .. "\n"), ":1:257:", "nesting deeper than 256 levels", "limit")
rejects(temp(("- "):rep(200000) .. "x\n"), ":1:513:", "nesting deeper than 256 levels")
local ok_deep = temp(("["):rep(256) .. ("]"):rep(256) .. "\n")
assert(core.load_yaml(ok_deep), "256 levels are allowed")
local bomb = { 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]' }
for i = 1, 8 do
  local prev, this = string.char(96 + i), string.char(97 + i)
  bomb[#bomb + 1] = ("%s: &%s [%s]"):format(this, this, ("*" .. prev .. ","):rep(8) .. "*" .. prev)
end
rejects(temp(table.concat(bomb, "\n") .. "\n"), "expands beyond the budget of 1000000 nodes", "limit on alias expansion")
do
  local big = os.tmpname()
  temps[#temps + 1] = big
  local f = assert(io.open(big, "wb"))
  local chunk = ("# padding\n"):rep(1024)
  for _ = 1, (16 * 1024 * 1024) // #chunk + 1 do f:write(chunk) end
  f:close()
  rejects(big, "file too large", "limit is 16777216 bytes = 16 MiB")
end

-- wrong arguments are Lua errors, not crashes
checks = checks + 1
assert(not pcall(core.load_yaml), "load_yaml() without a path must raise")
assert(not pcall(core.load_yaml, {}), "load_yaml({}) must raise")

-- the process is still fine after all that: a good load still works
assert(core.load_yaml "fixtures/yaml/good.yaml")

for _, n in ipairs(temps) do os.remove(n) end
for _, n in ipairs(temps) do
  if io.open(n) then fail("temporary file left behind: " .. n) end
end
print(("test_yaml: %d checks, %d bad-input cases, ok"):format(checks, bad_cases))
