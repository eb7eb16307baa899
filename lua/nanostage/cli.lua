-- The nanostage command line: `nanostage run SCRIPT [-o DIR] [ARGS...]` and friends.
local M = {}

function M.main(argv)
  local cmd = argv[1]
  if cmd == "run" and argv[2] then
    local script = argv[2]
    local chunk, err = loadfile(script)
    if not chunk then io.stderr:write("nanostage: ", err, "\n") return 1 end
    local args = table.move(argv, 3, #argv, 1, {})
    arg = args
    arg[0] = script
    chunk(table.unpack(args))
    return 0
  end
  io.stderr:write("usage: nanostage run SCRIPT [ARGS...]\n")
  return 2
end

return M
