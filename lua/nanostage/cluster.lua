-- Sweeps on the ranks of an `mpirun` job (docs/CLUSTER.md). Every rank runs
-- the same command line; rank 0 runs the script as a plain run would, and in
-- each sweep.run hands the cases out one at a time to the worker ranks, which
-- run the script too (so they have the stage, the options and the callbacks
-- of every sweep) but print nothing, write their other outputs to a scratch
-- directory of their own, and in sweep.run only compute the cases rank 0
-- sends them, each in a forked process as a plain run's workers do, writing
-- the case file into rank 0's sweep directory (a file system all ranks see).
-- Rank 0 records the cases in the manifest as they finish, so a killed job
-- resumes like a killed plain run. A plain run (no mpirun) never loads libmpi.
--   local cluster = require "nanostage.cluster"
--   cluster.start()        -- cli.main: MPI_Init when launched by mpirun
--   if cluster.worker() then ... end
local core = require "nanostage.core"
local json = require "nanostage.json"
local errors = require "nanostage.errors"

local M = {}

local mpi          -- the nanostage.mpi module once started
M.rank, M.size = 0, 1
M.host = nil       -- this rank's processor name
local seq = 0      -- sweeps begun in this process (the same count on every rank)
local scratch      -- a worker's output directory
local finished_by  -- the status rank 0 sent with FINISH, once received

-- raises unless this is a worker (worker = true) or rank 0 of an active job,
-- with a table s of the sweep's fields
local function need(who, s, worker)
  if not mpi or (M.rank > 0) ~= worker then
    error(("cluster.%s: only on %s of an mpirun job of more than one rank (cluster.start)")
      :format(who, worker and "a worker rank" or "rank 0"), 3)
  end
  if s ~= nil and (type(s) ~= "table" or type(s.jobs) ~= "table" or type(s.seq) ~= "number") then
    error(("cluster.%s: bad argument #1 (a sweep's fields {seq, jobs, ...} expected)"):format(who), 3)
  end
end

-- message tags
local HELLO, RESULT, JOB, END, FINISH, FAILED = 1, 2, 3, 4, 5, 6

-- cluster.launched() -> the job's size when this process was started by
-- mpirun (OpenMPI sets OMPI_COMM_WORLD_SIZE), else nil
function M.launched()
  local n = tonumber(os.getenv "OMPI_COMM_WORLD_SIZE" or "")
  return n and n >= 1 and n or nil
end

-- cluster.start(): under mpirun with more than one rank, loads nanostage/mpi.so
-- (globally: OpenMPI's plugins need libmpi's symbols) and initializes MPI; a
-- worker rank's standard output goes to /dev/null. Raises when the build has
-- no MPI module. Does nothing in a plain run or with one rank.
function M.start()
  local n = M.launched()
  if not n or n < 2 or mpi then return end
  local path = require("nanostage.library").installation().lua_c .. "/nanostage/mpi.so"
  if not core.fs_exists(path) then
    error(("nanostage: started by mpirun (%d ranks), but this build has no MPI support (%s is missing: "
      .. "build with libopenmpi-dev installed; docs/CLUSTER.md)"):format(n, path), 0)
  end
  local okg, gerr = package.loadlib(path, "*")
  if not okg then error(("nanostage: cannot load %s: %s"):format(path, tostring(gerr)), 0) end
  local open, lerr = package.loadlib(path, "luaopen_nanostage_mpi")
  if not open then error(("nanostage: cannot load %s: %s"):format(path, tostring(lerr)), 0) end
  mpi = open()
  M.rank, M.size, M.host = mpi.init()
  if M.rank > 0 then mpi.quiet() end
end

-- cluster.active() -> true in a job of more than one rank (after start)
function M.active() return mpi ~= nil end

-- cluster.worker() -> true on a worker rank (rank > 0 of an active job)
function M.worker() return mpi ~= nil and M.rank > 0 end

-- cluster.scratch() -> a worker rank's private output directory (made on
-- first use, removed by finish): what the script writes beside its sweeps
-- (reports, figures, CSVs) goes there, not over rank 0's files
function M.scratch()
  need("scratch", nil, true)
  if not scratch then
    scratch = ("%s/nanostage-rank%d.%d"):format(os.getenv "TMPDIR" or "/tmp", M.rank, core.proc_getpid())
    local ok, err = core.fs_mkdir_p(scratch)
    if not ok then error(err, 0) end
  end
  return scratch
end

-- removes a directory tree this process made (the scratch directory)
local function remove_tree(dir)
  for _, name in ipairs(core.fs_list(dir) or {}) do
    local p = dir .. "/" .. name
    if core.fs_isdir(p) then remove_tree(p) else core.fs_remove(p) end
  end
  core.fs_remove(dir)
end

-- cluster.finish(status[, message]) -> status: the end of the command on
-- every rank. Rank 0 tells the workers to end (FINISH). A worker whose script
-- failed (message: its error) tells rank 0 (FAILED: rank 0 raises it in its
-- next sweep, or ignores it once past them: its own outputs are whole); then
-- a worker waits for FINISH (rank 0 may still be writing its report) and ends
-- with rank 0's status. Removes the worker's scratch directory.
function M.finish(status, message)
  if not mpi then return status end
  status = math.tointeger(status) or 1
  if M.rank == 0 then
    for r = 1, M.size - 1 do mpi.send(r, FINISH, tostring(status)) end
  else
    if scratch then remove_tree(scratch) end
    if message and not finished_by then mpi.send(0, FAILED, tostring(message)) end
    while not finished_by do
      local _, tag, text = mpi.recv(0)
      if tag == FINISH then finished_by = tonumber(text) or 1 end
    end
    status = finished_by
  end
  mpi.finalize()
  mpi = nil
  return status
end

-- cluster.ended(e) -> true when e is the error a worker raises on rank 0's
-- FINISH inside a sweep (rank 0 ended early: its error is the one to show)
function M.ended(e) return type(e) == "table" and e.cluster_finished ~= nil end

-- a key of a sweep's case list: ranks that disagree on it ran different scripts
local function key_of(jobs)
  local labels = {}
  for i, j in ipairs(jobs) do labels[i] = j.label end
  return core.hash(json.encode(labels))
end

-- cluster.begin() -> the sweep's sequence number (call once per sweep.run on every rank)
function M.begin()
  seq = seq + 1
  return seq
end

-- cluster.distribute(s) -> the outcome handed to the workers: rank 0's side
-- of sweep number s.seq. s = {seq, dir (absolute), jobs (every job, for the
-- key), pending (the jobs to compute), limit (most to start), done = fn(job,
-- wall), failed = fn(job, error object), summary = fn() -> table (sent with
-- END, once every case is in)}. Each worker says HELLO when it reaches the
-- sweep and gets a case (JOB) for every HELLO or RESULT until none is left;
-- when all are in, every worker gets END with summary(). Returns true when
-- cases were left unstarted (the limit).
function M.distribute(s)
  need("distribute", s, false)
  local key = key_of(s.jobs)
  local workers = M.size - 1
  local next_i, started, busy, nbusy, idle, ended = 1, 0, {}, 0, {}, 0
  local function give(w)
    if next_i <= #s.pending and started < s.limit then
      local j = s.pending[next_i]
      busy[w] = { job = j, t0 = core.proc_clock() }
      mpi.send(w, JOB, json.encode { seq = s.seq, index = j.index, id = j.id, dir = s.dir })
      next_i, started, nbusy = next_i + 1, started + 1, nbusy + 1
    else
      idle[#idle + 1] = w
    end
  end
  local summary
  local function release()
    summary = summary or json.encode(s.summary())
    for _, w in ipairs(idle) do mpi.send(w, END, summary) end
    ended, idle = ended + #idle, {}
  end
  local hello = {}
  while ended < workers do
    if nbusy == 0 and #idle > 0 and (next_i > #s.pending or started >= s.limit) then release() end
    if ended == workers then break end
    local w, tag, text = mpi.recv()
    if tag == FAILED then
      errors.raise { kind = "solver", msg = ("mpirun: rank %d stopped: %s"):format(w, text) }
    end
    local m = json.decode(text)
    if tag == HELLO then
      if type(m) ~= "table" or m.seq ~= s.seq or m.key ~= key then
        errors.raise { kind = "input", msg = ("mpirun: rank %d is at sweep %s with other cases (%s) than rank 0 at "
          .. "sweep %d (%s): every rank must run the same script on the same inputs"):format(w,
          tostring(type(m) == "table" and m.seq), tostring(type(m) == "table" and m.key), s.seq, key) }
      end
      hello[w] = true
      give(w)
    elseif tag == RESULT and busy[w] and type(m) == "table" and m.id == busy[w].job.id then
      local b = busy[w]
      busy[w], nbusy = nil, nbusy - 1
      if m.ok then
        if not core.fs_exists(s.dir .. "/cases/" .. b.job.id .. ".json") then
          errors.raise { kind = "io", msg = ("mpirun: rank %d (%s) wrote case '%s' into %s/cases, but rank 0 (%s) "
            .. "does not see it: the sweep directory must be on a file system all nodes share (docs/CLUSTER.md)")
            :format(w, tostring(m.host), b.job.label, s.dir, M.host) }
        end
        s.done(b.job, core.proc_clock() - b.t0)
      else
        local e = errors.new(type(m.error) == "table" and m.error or { kind = "solver", msg = "worker failed" })
        e.msg = ("%s (on rank %d, %s)"):format(e.msg, w, tostring(m.host))
        s.failed(b.job, e)
      end
      give(w)
    else
      errors.raise { kind = "io", msg = ("mpirun: unexpected message (tag %d) from rank %d in sweep %d"):format(tag, w, s.seq) }
    end
  end
  return next_i <= #s.pending
end

-- cluster.serve(s) -> the summary rank 0 sent: a worker's side of sweep
-- number s.seq. s = {seq, jobs (every job of the sweep, in rank 0's order),
-- compute = fn(job, file) -> nil | error object (runs the case, writes
-- file)}. Raises {cluster_finished = status} when rank 0 ended instead.
function M.serve(s)
  need("serve", s, true)
  mpi.send(0, HELLO, json.encode { seq = s.seq, key = key_of(s.jobs) })
  while true do
    local _, tag, text = mpi.recv(0)
    if tag == FINISH then
      finished_by = tonumber(text) or 1
      error({ cluster_finished = finished_by }, 0)
    end
    local m = json.decode(text)
    if tag == END then return m end
    if tag ~= JOB or type(m) ~= "table" or m.seq ~= s.seq or not s.jobs[m.index] then
      error(("mpirun: rank %d got an unexpected message (tag %d) in sweep %d"):format(M.rank, tag, s.seq), 0)
    end
    local j = s.jobs[m.index]
    local e = s.compute(j, m.dir .. "/cases/" .. m.id .. ".json")
    mpi.send(0, RESULT, json.encode { id = m.id, ok = e == nil, error = e and errors.fields(e), host = M.host })
  end
end

return M
