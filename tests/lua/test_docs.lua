-- The doc test: every fenced code block of README.md and docs/*.md is run or
-- checked, so a wrong example fails CI (docs/STYLE of the examples: docs/API.md
-- "Examples in the documentation"). Per document, the blocks run in order in
-- one scratch directory (also $HOME), where build/ is the build tree:
--   ```lua   run with `nanostage run`; a line `print(...) --> TEXT` checks the
--            printed text (whitespace-insensitive, `...` matches anything)
--   ```sh    run with sh -e; exported variables carry over to the later blocks
--   ```yaml  a first line `# PATH` of a file of the source tree: the block is
--            an excerpt of that file (its lines in order); `# ~/PATH`: written
--            there; otherwise written to a file and `nanostage check`ed
--   ```json  must parse (nanostage.json)
--   ```      (no language) output or a diagram, not code
-- An HTML comment on the line before a fence changes that:
--   <!-- doctest: skip REASON -->      not run; the test prints the reason
--   <!-- doctest: excerpt PATH -->     its lines appear in order in PATH (a
--                                      source file); lines with `...` are gaps
--   <!-- doctest: file NAME -->        written to NAME, not run
--   <!-- doctest: prelude CODE -->     CODE runs before the block (one line)
--   <!-- doctest: from TEXT -->        an sh block runs from TEXT on
--   <!-- doctest: link NAME PATH -->   NAME in the scratch directory links to
--                                      PATH of the source tree (a fixture)
-- Any other language needs a directive. Set NS_DOCTEST=FILE.md to run one file.
local ns = require "nanostage"
local check = require "check"
local core = ns.core

local exe = os.getenv "NANOSTAGE_EXE"
if not exe then
  print "test_docs: NANOSTAGE_EXE not set, skipped"
  return
end
local src = arg[0]:match "^(.*)/tests/lua/[^/]*$"
local build = exe:match "^(.*)/bin/[^/]*$"
check.ok(src and build, "source and build trees from " .. arg[0] .. ", " .. exe)

local function q(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end
local function read(path)
  local f = assert(io.open(path))
  local s = f:read "a"
  f:close()
  return s
end
local function sh(cmd)
  local p = io.popen("( " .. cmd .. " ) 2>&1; echo \"rc=$?\"")
  local out = p:read "a"
  p:close()
  return out:gsub("rc=%d+\n?$", ""), tonumber(out:match "rc=(%d+)\n?$")
end

-- the fenced blocks of a Markdown text: {lang, text, line, directive = {verb, arg}}
local function blocks(text)
  local out, cur, prev, n = {}, nil, "", 0
  for line in (text .. "\n"):gmatch "([^\n]*)\n" do
    n = n + 1
    if cur then
      if line:match "^```%s*$" then
        out[#out + 1] = cur
        cur = nil
      else
        cur.text = cur.text .. line .. "\n"
      end
    elseif line:match "^```" then
      local verb, a = prev:match "^<!%-%- doctest: (%a+)%s*(.-)%s*%-%->$"
      cur = { lang = line:match "^```%s*(%S*)", text = "", line = n, directive = verb and { verb, a } }
    end
    prev = line
  end
  check.ok(cur == nil, "an unclosed code fence")
  return out
end

-- the block's code lines appear in order in the file, each as (part of) a
-- line; comments (which may paraphrase), blank lines and lines containing
-- `...` are gaps
local function excerpt(block, path)
  local file = read(src .. "/" .. path)
  local pos = 1
  for line in block:gmatch "[^\n]+" do
    local t = line:gsub("%s+%-%-%s.*$", ""):gsub("%s+#%s.*$", ""):match "^%s*(.-)%s*$"
    if t:match "^%-%-" or t:match "^#" then t = "" end
    if t ~= "" and not t:find("...", 1, true) then
      local at, e = file:find(t, pos, true)
      if not at then return nil, ("line %q not found (in order) in %s"):format(t, path) end
      pos = e + 1
    end
  end
  return true
end

-- rewrites `print(ARGS) --> TEXT` lines into checks of the printed text
local function with_expectations(code)
  local lines = {}
  for line in (code .. "\n"):gmatch "([^\n]*)\n" do
    local indent, args, want = line:match "^(%s*)print(%b())%s*%-%->%s*(.-)%s*$"
    if args then
      line = ("%s__doc_expect(%q, %d)%s"):format(indent, want, #lines + 1, args)
    end
    lines[#lines + 1] = line
  end
  return table.concat(lines, "\n")
end

local EXPECT = [[
local function norm(s) return (s:gsub("%s+", " "):gsub("^ ", ""):gsub(" $", "")) end
function __doc_expect(want, line)
  return function(...)
    local parts = {}
    for i = 1, select("#", ...) do parts[i] = tostring((select(i, ...))) end
    local got = table.concat(parts, "\t")
    print(got)
    local pat = "^" .. norm(want):gsub("[%^%$%(%)%%%.%[%]%*%+%-%?]", "%%%0"):gsub("%%%.%%%.%%%.", ".-") .. "$"
    if not norm(got):match(pat) then
      error(("doc line %d: printed %q, the document says %q"):format(line, got, want), 2)
    end
  end
end
]]

local stats = { run = 0, checked = 0, skipped = 0, text = 0 }
local skipped = {}

local function run_doc(doc)
  local path = src .. "/" .. doc
  local dir = check.tmpdir("doc_" .. doc:gsub("[^%w]", "_"))
  check.ok(core.fs_mkdir_p(dir), "scratch " .. dir)
  local links = { "build", "examples", "library", "templates" }
  for _, l in ipairs(links) do
    sh(("ln -sfn %s %s"):format(q(l == "build" and build or src .. "/" .. l), q(dir .. "/" .. l)))
  end
  local envfile = dir .. "/.docenv"
  check.write(envfile, ("export HOME=%s\nunset NANOSTAGE_PATH NANOSTAGE_ROOT\n"):format(q(dir)))
  local function in_dir(cmd)
    return sh(("cd %s && . ./.docenv && %s"):format(q(dir), cmd))
  end
  for i, b in ipairs(blocks(read(path))) do
    local where = ("%s:%d"):format(doc, b.line)
    local verb, a = table.unpack(b.directive or {})
    if verb == "link" then
      local name, target = a:match "^(%S+)%s+(%S+)$"
      check.ok(name and sh(("ln -sn %s %s"):format(q(src .. "/" .. target), q(dir .. "/" .. name))) == "",
        where .. ": link " .. a)
      links[#links + 1] = name
    end
    if verb == "skip" then
      check.ok(a ~= "", where .. ": skip needs a reason")
      stats.skipped = stats.skipped + 1
      skipped[#skipped + 1] = where .. ": " .. a
    elseif verb == "excerpt" then
      local ok, e = excerpt(b.text, a)
      check.ok(ok, where .. ": " .. tostring(e))
      stats.checked = stats.checked + 1
    elseif verb == "file" then
      check.write(dir .. "/" .. a, b.text)
      stats.checked = stats.checked + 1
    elseif b.lang == "" then
      stats.text = stats.text + 1
    elseif b.lang == "lua" then
      local code = (verb == "prelude" and (a .. "\n") or "") .. with_expectations(b.text)
      local file = check.write(("%s/block_%d.lua"):format(dir, i), EXPECT .. code)
      local out, status = in_dir(("%s run %s"):format(q(exe), q(file)))
      check.ok(status == 0, ("%s: the example fails (status %s):\n%s"):format(where, status, out))
      stats.run = stats.run + 1
    elseif b.lang == "sh" then
      local text = b.text
      if verb == "from" then
        local at = text:find(a, 1, true)
        check.ok(at, where .. ": no '" .. a .. "' in the block")
        text = text:sub(at)
      end
      local file = check.write(("%s/block_%d.sh"):format(dir, i), "set -e\n" .. text .. "\nexport -p > .docenv\n")
      local out, status = in_dir("sh " .. q(file))
      check.ok(status == 0, ("%s: the example fails (status %s):\n%s"):format(where, status, out))
      stats.run = stats.run + 1
    elseif b.lang == "json" then
      local v, e = ns.json.decode(b.text)
      check.ok(v ~= nil, ("%s: the JSON example does not parse: %s"):format(where, tostring(e)))
      stats.checked = stats.checked + 1
    elseif b.lang == "yaml" then
      local first = b.text:match "^#%s*(%S+)"
      if first and first:match "^~/" then
        local target = dir .. "/" .. first:sub(3)
        check.ok(core.fs_mkdir_p(target:match "^(.*)/"), "mkdir for " .. target)
        check.write(target, b.text)
        stats.checked = stats.checked + 1
      elseif first and io.open(src .. "/" .. first) then
        local ok, e = excerpt(b.text, first)
        check.ok(ok, where .. ": " .. tostring(e))
        local out, status = in_dir(("%s check %s"):format(q(exe), q(src .. "/" .. first)))
        check.ok(status == 0, where .. ": check " .. first .. ":\n" .. out)
        stats.checked = stats.checked + 1
      else
        local file = check.write(("%s/block_%d.yaml"):format(dir, i), b.text)
        local out, status = in_dir(("%s check %s"):format(q(exe), q(file)))
        check.ok(status == 0, ("%s: the YAML example fails check:\n%s"):format(where, out))
        stats.checked = stats.checked + 1
      end
    else
      check.ok(false, ("%s: a ```%s block needs a doctest directive (skip, excerpt, file)"):format(where, b.lang))
    end
  end
  for _, l in ipairs(links) do os.remove(dir .. "/" .. l) end -- the trees linked to stay untouched
end

local docs = { "README.md" }
for _, f in ipairs(core.fs_list(src .. "/docs") or {}) do
  if f:match "%.md$" then docs[#docs + 1] = "docs/" .. f end
end
table.sort(docs)
local only = os.getenv "NS_DOCTEST"
for _, d in ipairs(docs) do
  if not only or d:find(only, 1, true) then run_doc(d) end
end
for _, s in ipairs(skipped) do print("not run: " .. s) end
print(("test_docs: %d documents; %d examples run, %d checked (excerpts, files), %d not run (reasons above), "
  .. "%d text blocks"):format(#docs, stats.run, stats.checked, stats.skipped, stats.text))
check.done "test_docs"
