-- core.httpd (lua/services/httpd.c) without a client: arguments, the port, and the
-- worker contract of httpd_after_fork (the HTTP side: tests/gui/api.test.js).
local core = require "nanostage.core"
local check = require "check"

check.raises({ "handler must be a function" }, core.httpd, { port = 0 })
check.raises({ "port must be 0..65535" }, core.httpd, { handler = print, port = 70000 })
check.raises({ "only in a worker forked from a server" }, core.httpd_after_fork) -- before any server

local s = assert(core.httpd { handler = function() return 200, {}, "" end, port = 0 })
local port = s:port()
check.ok(port > 0 and port <= 65535, "a free port was chosen: " .. port)
s:step(0) -- nothing pending: returns at once
check.raises({ "only in a worker forked from a server" }, core.httpd_after_fork) -- in the server's process

-- a worker closes the server's sockets (not its files) and may drop its copy
local f = assert(io.open(check.tmpdir "test_httpd" .. "/kept.txt", "w"))
local pid = assert(core.proc_fork(function()
  local n = core.httpd_after_fork()
  local ok = n >= 1 and f:write "file still open" and f:flush()
  s:close() -- the worker's copy: not stopped (the parent's sockets stay)
  return ok and 0 or 1
end))
local _, how, code = core.proc_wait(pid)
check.ok(how == "exit" and code == 0, "the worker closed the sockets and kept its file")
check.eq(s:port(), port, "the parent's server still listens")
s:close()
s:close() -- idempotent
check.raises({ "the server is closed" }, s.port, s)
f:close()
check.done "test_httpd"
