#!/bin/sh
# Benchmark: instruction counts of the default run (valgrind's callgrind:
# exact and independent of the machine's load, docs/PERFORMANCE.md).
#
#   sh tests/bench/bench_instructions.sh NANOSTAGE [STAGE]
#
# Prints, for STAGE (default htype_reference):
#   - one right-hand side: core.bench_rhs at the equilibrium, t = 0.3 s,
#     10 000 evaluations, instructions inside ns_rhs divided by 10 000;
#   - `nanostage simulate STAGE`, the whole process: its instructions, those of
#     the integration (ns_simulate), of the integrator's steps (CVode or
#     ERKStepEvolve) and of the right-hand sides in them (ns_rhs), the RHS
#     evaluations and steps of the run (summary.json), and the overhead: the
#     integration over RHS evaluations × one RHS.
set -eu
exe=${1:?usage: bench_instructions.sh NANOSTAGE [STAGE]}
stage=${2:-htype_reference}
command -v valgrind > /dev/null || { echo "bench_instructions.sh: valgrind is not installed" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/ns-instr.XXXXXX")
trap 'rm -rf "$work"' EXIT

cat > "$work/rhs.lua" << EOF
local ns = require "nanostage"
local model = ns.stage("$stage"):compile()
local eq = model:equilibrium()
ns.core.bench_rhs(model, eq.x, 0.3, 10000)
EOF
valgrind --tool=callgrind --callgrind-out-file="$work/rhs.out" --toggle-collect=ns_rhs \
  "$exe" run "$work/rhs.lua" > "$work/rhs.log" 2>&1
rhs=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/rhs.log")
rhs=$((rhs / 10000))
echo "one right-hand side: $rhs instructions"

valgrind --tool=callgrind --callgrind-out-file="$work/run.out" "$exe" simulate "$stage" -o "$work/run" \
  > "$work/run.log" 2>&1
# inclusive cost of a function (the first row callgrind_annotate gives for it)
incl() {
  callgrind_annotate --inclusive=yes --threshold=100 "$work/run.out" 2>/dev/null |
    awk -v f="$1" '$0 ~ f { gsub(",", "", $1); print $1; exit }'
}
total=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/run.log")
sim=$(incl ':ns_simulate \\[')
steps_fn=$(incl ':(CVode|ERKStepEvolve) \\[')
in_rhs=$(incl ':ns_rhs \\[')
evals=$(sed -n 's/^ *"rhs_evals": \([0-9]*\).*/\1/p' "$work/run/summary.json" | head -1)
steps=$(sed -n 's/^ *"steps": \([0-9]*\),*$/\1/p' "$work/run/summary.json" | head -1)
echo "nanostage simulate $stage, whole process: $total instructions"
echo "  integration (ns_simulate): $sim"
echo "  integrator's steps (CVode / ERKStepEvolve): $steps_fn"
echo "  right-hand sides in them (ns_rhs): $in_rhs"
echo "  RHS evaluations: $evals, steps: $steps"
awk -v s="$sim" -v e="$evals" -v r="$rhs" -v t="$total" 'BEGIN {
  printf "  overhead: integration / (RHS evaluations × one RHS) = %.2f; whole process / (…) = %.2f\n", s / (e * r), t / (e * r) }'
