-- Every document the repository cites is in the repository, and every cited
-- section exists: each `NAME.md` (a project document: upper-case name) in a
-- source, library, template, test or doc file must resolve to a file — relative
-- to the citing file, to the repository root, or in docs/ — and each section
-- number cited right after it (`docs/MODEL.md §4.5`, `docs/MODEL.md §3, §8`,
-- `§1-2`, `docs/MODEL.md section 4.1`) must be the number of one of that file's
-- headings (`## 4. Generators`, `### 4.5 Servo control`).
local core = require "nanostage.core"
local check = require "check"

local root = "../.."                               -- the test runs in tests/lua
check.ok(core.fs_exists(root .. "/docs/MODEL.md"), "docs/MODEL.md exists")

-- directories that hold no cited text of the project: build trees, outputs, git, npm packages
local SKIP_DIR = { [".git"] = true, out = true, node_modules = true }
local function skipped_dir(name) return SKIP_DIR[name] or name:match "^build" end
local TEXT = { c = true, h = true, lua = true, md = true, yaml = true, yml = true, txt = true, cmake = true, sh = true }
-- placeholders in usage lines, not citations
local PLACEHOLDER = { ["FILE.md"] = true, ["NAME.md"] = true }

local files = {}
local function walk(dir, rel)
  for _, name in ipairs(core.fs_list(dir)) do
    local path, r = dir .. "/" .. name, rel == "" and name or (rel .. "/" .. name)
    if core.fs_isdir(path) then
      if not skipped_dir(name) then walk(path, r) end
    else
      local ext = name:match "%.([%w]+)$"
      if (ext and TEXT[ext]) or name == "CMakeLists.txt" or r == ".ci/run" then files[#files + 1] = r end
    end
  end
end
walk(root, "")
check.ok(#files > 100, ("the repository's text files found (%d)"):format(#files))

local function read(rel)
  local f = assert(io.open(root .. "/" .. rel, "rb"))
  local s = f:read "a"
  f:close()
  return s
end

-- a cited name resolved to a repository path, or nil
local function resolve(from, name)
  local dir = from:match "^(.*)/[^/]*$" or ""
  local candidates = { (dir ~= "" and dir .. "/" or "") .. name, name }
  if not name:find("/", 1, true) then candidates[#candidates + 1] = "docs/" .. name end
  for _, c in ipairs(candidates) do
    -- normalize a/b/../c
    local parts = {}
    for p in c:gmatch "[^/]+" do
      if p == ".." then parts[#parts] = nil elseif p ~= "." then parts[#parts + 1] = p end
    end
    local n = table.concat(parts, "/")
    if core.fs_exists(root .. "/" .. n) and not core.fs_isdir(root .. "/" .. n) then return n end
  end
end

-- the section numbers of a document's headings: "4.5", "0", ...
local sections = {}
local function sections_of(path)
  if sections[path] then return sections[path] end
  local s = {}
  for line in (read(path) .. "\n"):gmatch "([^\n]*)\n" do
    local num = line:match "^#+%s+(%d[%d%.]*)"
    if num then s[(num:gsub("%.$", ""))] = true end
  end
  sections[path] = s
  return s
end

local bad, cited, nsec = {}, 0, 0
for _, rel in ipairs(files) do
  local text = read(rel)
  local lineno_at = function(pos) local _, n = text:sub(1, pos):gsub("\n", "") return n + 1 end
  local init = 1
  while true do
    local s, e, name = text:find("([%w_%./%-]*%.md)", init)
    if not s then break end
    init = e + 1
    local base = name:match "([^/]*)$"
    if base:match "^%u[%u%d_]*%.md$" and not PLACEHOLDER[base] then
      cited = cited + 1
      local target = resolve(rel, name)
      if not target then
        bad[#bad + 1] = ("%s:%d: cites %s, which the repository does not contain"):format(rel, lineno_at(s), name)
      else
        -- the section list right after the name: [,]? (§|section) N[-–N] (, §N[-–N])*
        local rest = text:sub(e + 1, e + 200)
        local list = rest:match "^[ ,]*§%s*[%d][%d%.%s,§%-–]*" or rest:match "^[ ,]*section%s+[%d][%d%.]*"
        if list then
          local secs = sections_of(target)
          for num in list:gmatch "%d[%d%.]*" do
            num = num:gsub("%.$", "")
            nsec = nsec + 1
            if not secs[num] then
              bad[#bad + 1] = ("%s:%d: cites %s §%s, which has no such section"):format(rel, lineno_at(s), name, num)
            end
          end
        end
      end
    end
  end
end
check.ok(cited > 100 and nsec > 50, ("citations found: %d documents, %d sections"):format(cited, nsec))
check.ok(#bad == 0, #bad .. " citation(s) outside the repository:\n" .. table.concat(bad, "\n"))
check.done "test_doc_citations"
