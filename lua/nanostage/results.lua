-- Result sets: the files of one run in one directory, written so that the
-- directory holds either the old set or the whole new one, and a manifest
-- that readers check (docs/RESULTS.md).
--   local results = require "nanostage.results"
--   results.write(dir, { { "summary.json", text }, { "timeseries.csv", function(temp) ... end } },
--                 { run = hash, stage = name })
--   local m, why = results.verify(dir, hash)   -- nil, why: redo or refuse the set
local core = require "nanostage.core"
local json = require "nanostage.json"
local api = require "nanostage.api"

local M = {}

M.FORMAT = "nanostage-results/1"
M.MANIFEST = "manifest.json"

local function fail(msg) error(msg, 0) end

-- results.write(dir, files, info) -> dir. files = {{name, content}, ...},
-- content a string or function(temp) -> true | nil, message that writes into
-- temp (core.fs_temp); info = {run = the run's hash, stage = name, ...}
-- (stored in the manifest). Every file is written to a temporary and synced
-- first; then the old manifest is removed, the files are renamed in, and the
-- new manifest (format, run, stage, files = {name = {size, sha256}}) is
-- written last. Leftover temporaries of dead writers are removed first.
-- Raises on I/O errors (and on Ctrl-C) with nothing of the new set renamed in.
function M.write(dir, files, info)
  api.arg("results.write", 1, "dir", dir, "string")
  api.arg("results.write", 2, "files", files, api.list_of("a list of {name, content}", "table"))
  api.arg("results.write", 3, "info", info, "table", true)
  local ok, err = core.fs_mkdir_p(dir)
  if not ok then fail(err) end
  ok, err = core.fs_clean_temps(dir)
  if not ok then fail(err) end
  local temps, listed = {}, {}
  local function abandon(msg)
    for _, t in ipairs(temps) do t:discard() end
    fail(msg)
  end
  for i, f in ipairs(files) do
    local name, content = f[1], f[2]
    if type(name) ~= "string" or name:find "/" or name == M.MANIFEST or name:sub(1, 1) == "." then
      abandon(("results.write: file %d: expected a plain file name other than %s, got %s")
              :format(i, M.MANIFEST, tostring(name)))
    end
    local t, terr = core.fs_temp(dir .. "/" .. name)
    if not t then abandon(terr) end
    temps[i] = t
    local wok, werr
    if type(content) == "function" then wok, werr = content(t) else wok, werr = t:write(content) end
    if not wok then abandon(werr) end
    local cok, size, sha = t:close()
    if not cok then abandon(size) end
    listed[name] = { size = size, sha256 = sha }
  end
  local manifest = dir .. "/" .. M.MANIFEST
  if core.fs_exists(manifest) then
    ok, err = core.fs_remove(manifest)
    if not ok then abandon(err) end
    ok, err = core.fs_sync_dir(dir)
    if not ok then abandon(err) end
  end
  for _, t in ipairs(temps) do
    ok, err = t:commit()
    if not ok then abandon(err) end
  end
  local m = {}
  for k, v in pairs(info or {}) do m[k] = v end
  m.format, m.files = M.FORMAT, listed
  ok, err = core.fs_write_atomic(manifest, json.encode(m, true) .. "\n")
  if not ok then fail(err) end
  return dir
end

-- results.verify(dir[, run]) -> manifest | nil, why: the set in dir is whole
-- when its manifest has this format (and names the run's hash run, if given)
-- and every file it lists has its recorded size and SHA-256
function M.verify(dir, run)
  api.arg("results.verify", 1, "dir", dir, "string")
  api.arg("results.verify", 2, "run", run, "string", true)
  local path = dir .. "/" .. M.MANIFEST
  local f = io.open(path, "rb")
  if not f then return nil, ("%s: no manifest (the set is incomplete or was not written by nanostage)"):format(path) end
  local text = f:read "a"
  f:close()
  local m = json.decode(text)
  if type(m) ~= "table" or m.format ~= M.FORMAT or type(m.files) ~= "table" then
    return nil, ("%s: not a manifest of format %s"):format(path, M.FORMAT)
  end
  if run and m.run ~= run then
    return nil, ("%s: the set is of run %s, not %s"):format(path, tostring(m.run), run)
  end
  local names = {}
  for name in pairs(m.files) do names[#names + 1] = name end
  table.sort(names)
  for _, name in ipairs(names) do
    local want = m.files[name]
    if type(name) ~= "string" or name:find "/" or type(want) ~= "table" then
      return nil, ("%s: malformed entry %s"):format(path, tostring(name))
    end
    local ok, size, sha = core.fs_digest(dir .. "/" .. name)
    if not ok then return nil, size end
    if size ~= want.size or sha ~= want.sha256 then
      return nil, ("%s/%s: %d bytes, SHA-256 %s; the manifest says %s bytes, %s (the set is mixed or changed)")
                  :format(dir, name, size, sha, tostring(want.size), tostring(want.sha256))
    end
  end
  return m
end

return M
