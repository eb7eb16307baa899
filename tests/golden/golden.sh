#!/bin/sh
# The golden outputs: what a refactor must leave unchanged to the last printed
# digit (docs/RELIABILITY.md, "Golden outputs").
#
#   sh tests/golden/golden.sh check  NANOSTAGE WORKDIR   the test (CTest golden/outputs)
#   sh tests/golden/golden.sh update NANOSTAGE [WORKDIR] regenerate tests/golden/expected/
#
# The outputs: the dump of every bundled stage instance, the summary.json of
# `nanostage simulate` of each (and the SHA-256 of its timeseries.csv), the
# modes and FRF tables of three stages, and the reports, findings and tables
# of the quick studies S0 and S5 (the cheap ones; the others take minutes).
# Removed before the comparison, as they vary from run to run or machine to
# machine: summary.json's "wall_s" and "versions" lines, and the output path.
# `check` compares byte for byte and names each differing file with its first
# differing line. A deliberate numerical change regenerates the goldens with
# `update` and says why in its commit message.
set -u
mode=${1:-}; exe=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
expected=$here/expected
case "$mode" in check|update) ;; *) echo "usage: golden.sh check|update NANOSTAGE [WORKDIR]" >&2; exit 2;; esac
[ -x "$exe" ] || { echo "golden.sh: '$exe' is not an executable nanostage" >&2; exit 2; }
exe=$(cd "$(dirname "$exe")" && pwd)/$(basename "$exe")
work=${3:-${TMPDIR:-/tmp}/nanostage-golden.$$}
raw=$work/raw; got=$work/outputs
rm -rf "$raw" "$got"; mkdir -p "$raw" "$got"
cd "$here/../.." || exit 2 # the source tree: examples/studies are found from the executable's root

stages="htype_reference htype_reference_closed_loop htype_reference_isolated htype_packaging_original
        htype_packaging_optimized single_axis_reference stacked_xy_reference"
fail=0
run() { # run LOG CMD...: the command's output in LOG; a failure is reported, not fatal
  log=$1; shift
  "$@" > "$log" 2>&1 || { echo "golden.sh: '$*' failed:"; sed 's/^/  /' "$log"; fail=1; }
}
# normalize SRC DST: the output path and what varies from run to run removed
normalize() {
  mkdir -p "$(dirname "$2")"
  sed -e "s#$raw#OUT#g" -e '/^ *"wall_s": /d' \
      -e '/^ *"\(libyaml\|lua\|nanostage\|sundials\)": "[^"]*",\{0,1\}$/d' "$1" > "$2"
}

for s in $stages; do
  run "$raw/dump_$s.log" "$exe" dump "$s" -o "$raw/dump_$s.json"
  normalize "$raw/dump_$s.json" "$got/dump/$s.json"
  run "$raw/sim_$s.log" "$exe" simulate "$s" -o "$raw/sim_$s"
  normalize "$raw/sim_$s/summary.json" "$got/summary/$s.json"
  (cd "$raw/sim_$s" && sha256sum timeseries.csv | sed "s# timeseries.csv# $s/timeseries.csv#") >> "$got/timeseries.sha256"
done
for s in htype_reference single_axis_reference stacked_xy_reference; do
  run "$raw/modes_$s.log" "$exe" modes "$s" -o "$raw/modes_$s"
  for f in "$raw/modes_$s"/*.csv "$raw/modes_$s"/modes.json; do normalize "$f" "$got/modes/$s/${f##*/}"; done
done
for id in S0 S5; do
  run "$raw/study_$id.log" "$exe" study "$id" --quick -o "$raw/$id"
  (cd "$raw/$id" && find . -name '*.csv' -o -name '*.md' -o -name findings.json) | sort | while read -r f; do
    normalize "$raw/$id/$f" "$got/studies/$id/${f#./}"
  done
done

if [ "$mode" = update ]; then
  rm -rf "$expected"; mkdir -p "$expected"
  cp -R "$got"/. "$expected"/
  echo "golden.sh: wrote $(cd "$expected" && find . -type f | wc -l) files to $expected"
  [ $fail = 0 ] || echo "golden.sh: some commands failed (above); the goldens are incomplete"
  exit $fail
fi

# check: every golden file against the new one, and no file without a golden
n=0
for f in $(cd "$expected" && find . -type f | sort); do
  n=$((n + 1))
  f=${f#./}
  if [ ! -f "$got/$f" ]; then echo "golden: tests/golden/expected/$f: not produced any more"; fail=1; continue; fi
  if ! cmp -s "$expected/$f" "$got/$f"; then
    line=$(cmp "$expected/$f" "$got/$f" 2>/dev/null | sed -n 's/.* line \([0-9]*\).*/\1/p')
    line=${line:-1}
    echo "golden: tests/golden/expected/$f differs, first at line $line:"
    echo "  golden: $(sed -n "${line}p" "$expected/$f" | cut -c1-200)"
    echo "  now:    $(sed -n "${line}p" "$got/$f" | cut -c1-200)"
    fail=1
  fi
done
for f in $(cd "$got" && find . -type f | sort); do
  f=${f#./}
  [ -f "$expected/$f" ] || { echo "golden: $f is new (no golden for it)"; fail=1; }
done
if [ $fail = 0 ]; then
  echo "golden: all $n outputs identical to tests/golden/expected"
  rm -rf "$work"
else
  echo "golden: outputs differ from the goldens (the new ones are in $got). If the change is deliberate," \
       "regenerate them with: sh tests/golden/golden.sh update $exe  (and say why in the commit)"
fi
exit $fail
