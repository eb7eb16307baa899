-- The nanostage Lua package: the library, stage instances, runs.
--   local ns = require "nanostage"
--   local stage = ns.stage "htype_reference"
--   stage:set("drive.y.dx", "5 mm")
--   local run = stage:simulate{}
--   print(run:table())
local core = require "nanostage.core"
local library = require "nanostage.library"
local template = require "nanostage.template"

local ns = {
  core = core,
  library = library,
  template = template,
  schema = require "nanostage.schema",
  json = require "nanostage.json",
  version = core.version,
  options = { output = nil }, -- set by `nanostage run -o DIR`
}

-- ns.stage(name | {template = ..., params = ...}) -> a stage instance
function ns.stage(spec) return require("nanostage.stage").new(spec) end

-- ns.add_path(dir): a user library directory (YAML components; templates in
-- dir/templates)
function ns.add_path(dir)
  library.add_path(dir)
  local core_ = core
  if core_.fs_isdir(dir .. "/templates") then template.add_path(dir .. "/templates") end
end

-- ns.output(default) -> the run directory: `-o DIR` if given, else default
function ns.output(default) return ns.options.output or default end

return ns
