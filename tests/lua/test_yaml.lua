-- Tests of core.load_yaml: scalar resolution, marks, aliases, and every class of bad input.
local core = require "nanostage.core"

local check = require "check"

-- load_yaml(path) must fail (nil, message) with a one-line message containing every substring
local function rejects(path, ...)
  local msg = check.rejects({ ... }, core.load_yaml, path)
  if msg:find("\n", 1, true) then error(path .. ": message is not one line: " .. msg, 2) end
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
check.eq(doc.name, "tfx_good", "plain string")
check.eq(doc.gap, "5 um", "quantity stays a string")
check.eq(math.type(doc.count), "integer", "integer type")
check.eq(doc.count, 12, "integer")
check.eq(doc.neg, -3.5, "negative float")
check.eq(doc.small, 1e-6, "exponent")
check.eq(doc.big, math.huge, ".inf")
check.eq(doc.nbig, -math.huge, "-.inf")
check.eq(doc.nan ~= doc.nan, true, ".nan")
check.eq(doc.yes, true, "true")
check.eq(doc.no, false, "false")
check.eq(doc.nothing, core.null, "null")
check.eq(doc.tilde, core.null, "~")
check.eq(doc.empty, core.null, "empty value")
check.eq(doc.quoted, "12", "quoted number stays a string")
check.eq(doc.single, "true", "quoted boolean stays a string")
check.eq(doc.hex, 31, "hex integer")
check.eq(#doc.list, 3, "flow sequence length")
check.eq(doc.list[2], 2.5, "flow sequence element")
check.eq(doc.list[3].a, "b", "mapping in a sequence")
check.eq(doc.alias, doc.anchor, "alias is a shared reference")
check.eq(doc.block[2], "two", "block sequence")
check.eq(doc.nested.deeper.deepest, "3 bar", "nested mapping")
check.eq(type(core.null), "userdata", "null sentinel type")

-- marks: keys, values, tables, sequence elements
check.eq(marks.file, "fixtures/yaml/good.yaml", "marks.file")
check.eq(getmetatable(marks).__mode, "k", "marks are weak-keyed")
local m = marks[doc].gap
check.eq(m.line, 4, "key line")
check.eq(m.col, 1, "key col")
check.eq(m.vline, 4, "value line")
check.eq(m.vcol, 6, "value col")
check.eq(marks[doc][0].line, 2, "root table line")
check.eq(marks[doc.list][3].vcol, 16, "sequence element col")
check.eq(marks[doc.nested.deeper].deepest.line, 27, "nested key line")
check.eq(marks[doc.nested.deeper].deepest.col, 5, "nested key col")
check.eq(marks[doc.nested][0].line, 26, "nested table line")

-- a scalar document and a document marker
local p = temp "--- 42\n"
check.eq(core.load_yaml(p), 42, "scalar document")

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
check.ok(not pcall(core.load_yaml), "load_yaml() without a path must raise")
assert(not pcall(core.load_yaml, {}), "load_yaml({}) must raise")

-- the process is still fine after all that: a good load still works
assert(core.load_yaml "fixtures/yaml/good.yaml")

for _, n in ipairs(temps) do os.remove(n) end
for _, n in ipairs(temps) do
  if io.open(n) then error("temporary file left behind: " .. n) end
end
check.done "test_yaml"
