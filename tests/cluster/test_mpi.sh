#!/bin/sh
# Sweeps on an mpirun job (docs/CLUSTER.md): the same command line under
# `mpirun -n 3` (rank 0 hands out, two worker ranks compute) writes the same
# files, byte for byte, as the plain run with two forked workers: the case
# JSON and series, the CSV, the HDF5 file, the manifest (but for its wall
# times), a failing case reported the same way; then a worker rank killed
# mid-sweep (OpenMPI aborts the job) and the same command again: the cases
# finished before the kill are reused, the rest computed, and the files are
# again the forked run's. Skipped (77) without mpirun or without the MPI module.
# usage: test_mpi.sh NANOSTAGE_EXE TMPDIR
set -u
exe=$1 tmp=$2
here=$(cd "$(dirname "$0")" && pwd)
command -v mpirun >/dev/null 2>&1 || { echo "test_mpi: no mpirun (openmpi-bin): skipped"; exit 77; }
prefix=$(dirname "$(dirname "$(readlink -f "$exe")")")
[ -f "$prefix/lib/lua/5.4/nanostage/mpi.so" ] || { echo "test_mpi: this build has no MPI module: skipped"; exit 77; }
# a container without a network: shared memory only, no remote launch; as root
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_plm=isolated
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_orte_base_help_aggregate=0
# the sanitizer build: Open MPI's plugins stay loaded to the end, so that
# LeakSanitizer names them and tests/fuzz/lsan.supp can suppress their leaks
export OMPI_MCA_mca_base_component_disable_dlclose=1
# and the slow unwinder: Open MPI's libraries have no frame pointers, the fast
# one stops in them with "<unknown module>" frames that no suppression matches
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}fast_unwind_on_malloc=0"
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp" || exit 1
fail=0
check() { if [ "$1" = 0 ]; then echo "ok: $2"; else echo "FAILED: $2"; fail=1; fi; }
# every file of sweep directory $1 equal to $2's (the manifest without wall_s)
same_files() {
  a=$1 b=$2 bad=0
  [ -n "$(cd "$a" 2>/dev/null && find . -name '*.json')" ] || { echo "  no files in $a"; return 1; }
  for f in $(cd "$a" && find . -type f ! -name .lock | sort); do
    if [ "$f" = ./manifest.json ]; then
      sed '/"wall_s"/d' "$a/$f" > m_a; sed '/"wall_s"/d' "$b/$f" > m_b
      cmp -s m_a m_b || { echo "  differs: $f"; bad=1; }
    else
      cmp -s "$a/$f" "$b/$f" || { echo "  differs: $f"; bad=1; }
    fi
  done
  [ "$(cd "$a" && find . -type f ! -name .lock | sort)" = "$(cd "$b" && find . -type f ! -name .lock | sort)" ] \
    || { echo "  the file lists differ"; bad=1; }
  return $bad
}

scratch_count() { ls "${TMPDIR:-/tmp}" | grep -c '^nanostage-rank[0-9]*\.[0-9]*$'; }
scratch_before=$(scratch_count)
"$exe" run "$here/sweep_job.lua" -o forked > forked.out 2> forked.err
check $? "the forked run"
mpirun --oversubscribe -n 3 "$exe" run "$here/sweep_job.lua" -o ranks > ranks.out 2> ranks.err
check $? "the run on 3 ranks"
cmp -s forked.out ranks.out; check $? "the same output, printed once: $(cat ranks.out)"
grep -q "cases=5 computed=4 reused=0 failed=1 planted failure of case drive.y.dx = 15 mm" ranks.out
check $? "four distinct cases computed, the failing one reported"
same_files forked/sw ranks/sw; check $? "every file of the sweep equal to the forked run's"
[ "$(ls ranks/sw/cases | wc -l)" = 8 ]; check $? "4 successful distinct cases: JSON + series each"
[ "$(scratch_count)" = "$scratch_before" ]; check $? "the worker ranks' scratch directories removed"

# a worker rank killed mid-sweep: the job aborts; the same command resumes
NS_TEST_WORKERS=2 mpirun --oversubscribe -n 3 "$exe" run "$here/sweep_job.lua" -o killed > killed.out 2> killed.err &
job=$!
# (as soon as the manifest records a case, however long that takes: the
# sanitizer build on a loaded machine needs minutes)
while kill -0 $job 2>/dev/null && ! grep -q '"label"' killed/sw/manifest.json 2>/dev/null; do sleep 0.2; done
victim=
for p in $(pgrep -P $job); do
  tr '\0' '\n' < /proc/$p/environ 2>/dev/null | grep -q '^OMPI_COMM_WORLD_RANK=2$' && victim=$p
done
[ -n "$victim" ] && kill -9 "$victim"
wait $job
rc=$?
[ -n "$victim" ] && [ $rc != 0 ]; check $? "rank 2 killed (pid ${victim:-none}): mpirun ended with status $rc"
done_before=$(grep -c '"label"' killed/sw/manifest.json 2>/dev/null)
done_before=${done_before:-0}
mpirun --oversubscribe -n 3 "$exe" run "$here/sweep_job.lua" -o killed > resumed.out 2> resumed.err
check $? "the resumed run"
reused=$(sed -n 's/.*reused=\([0-9]*\).*/\1/p' resumed.out)
computed=$(sed -n 's/.*computed=\([0-9]*\).*/\1/p' resumed.out)
[ "$reused" = "$done_before" ] && [ $((reused + computed)) = 4 ] && grep -q "failed=1 planted" resumed.out
check $? "resumed: $done_before finished before the kill reused, $computed computed, the failing case tried again"
same_files forked/sw killed/sw; check $? "after the resume every file equal to the forked run's"
[ $fail = 0 ] || { echo "--- ranks.err"; cat ranks.err; echo "--- killed.err"; cat killed.err; echo "--- resumed.err"; cat resumed.err; }
exit $fail
