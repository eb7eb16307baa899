#!/bin/sh
# Installs the build into a temporary prefix, moves the prefix, and uses it
# from there (docs/INSTALL.md): the main stage and a study from the moved
# prefix, a stock lua5.4 on the prefix's standard paths and through
# `nanostage env`, the man page, and a C program built against the kernel
# with find_package(nanostage) and with pkg-config.
#   test_install.sh BUILD_DIR SOURCE_DIR TMP_DIR
# Sanitized builds: NS_LUA_PRELOAD, LD_PRELOAD for lua5.4 (the ASan runtime);
# NS_SANITIZE_FLAGS, the compiler flags a C program linking the kernel needs.
set -eu
build=$1 src=$2 tmp=$3
fail() { echo "test_install: $*" >&2; exit 1; }
rm -rf "$tmp"
mkdir -p "$tmp/work"
unset NANOSTAGE_ROOT NANOSTAGE_PATH LUA_PATH LUA_CPATH LUA_PATH_5_4 LUA_CPATH_5_4
lua() { env LD_PRELOAD="${NS_LUA_PRELOAD:-}" ASAN_OPTIONS=detect_leaks=0 lua5.4 "$@"; }

cmake --install "$build" --prefix "$tmp/p1" >"$tmp/install.log"
mv "$tmp/p1" "$tmp/moved"
P=$tmp/moved
cd "$tmp/work" # neither the source nor the build tree

# the main stage and a study, from the moved prefix
"$P/bin/nanostage" simulate htype_reference -o "$tmp/work/ref" >"$tmp/simulate.log" || fail "simulate: $(cat "$tmp/simulate.log")"
test -s "$tmp/work/ref/summary.json" || fail "simulate wrote no summary.json"
"$P/bin/nanostage" study S0 --quick -o "$tmp/work/s0" >"$tmp/study.log" 2>&1 || fail "study S0: $(cat "$tmp/study.log")"
test -s "$tmp/work/s0/report.md" || fail "study S0 wrote no report.md"
# its templates and library are the prefix's, not the source tree's
"$P/bin/nanostage" describe htype | grep -q "($P/share/nanostage/templates/" || fail "describe: templates not from $P"
"$P/bin/nanostage" env | grep -qF "LUA_PATH='$P/share/lua/5.4/?.lua;" || fail "env does not name $P"

# a stock lua5.4 with the prefix's standard search paths, and through env
LUA_PATH="$P/share/lua/5.4/?.lua;$P/share/lua/5.4/?/init.lua;;" LUA_CPATH="$P/lib/lua/5.4/?.so;;" lua -e "
  local ns = require 'nanostage'
  assert(ns.library.root() == '$P/share/nanostage', ns.library.root())
  local eq = ns.stage('htype_reference'):equilibrium()
  assert(eq.residual < 1e-9, eq.residual)
  print('stock lua5.4 from the prefix: equilibrium residual', eq.residual)" || fail "stock lua5.4"
(eval "$("$P/bin/nanostage" env)" && lua -e "assert(require('nanostage').library.root() == '$P/share/nanostage')") \
  || fail "lua5.4 after eval \"\$(nanostage env)\""

# the man page, and the help of every command
man=$P/share/man/man1/nanostage.1
test -s "$man" || fail "no man page at $man"
for c in run simulate dump check describe bearing modes list study env help; do
  grep -q "^\.SS nanostage $c" "$man" || fail "the man page lacks the command $c"
  "$P/bin/nanostage" "$c" --help | grep -q "^usage: nanostage $c" || fail "$c --help"
done

# C users of the kernel: find_package(nanostage) and pkg-config
san=${NS_SANITIZE_FLAGS:-}
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_C_FLAGS="$san" >"$tmp/consumer.log" 2>&1 \
  || fail "find_package(nanostage): $(cat "$tmp/consumer.log")"
cmake --build "$tmp/consumer" >>"$tmp/consumer.log" 2>&1 || fail "consumer build: $(cat "$tmp/consumer.log")"
test "$("$tmp/consumer/myprog")" = "rest scan_work" || fail "consumer output"
pc=$(find "$P" -name nanostage.pc)
# shellcheck disable=SC2046,SC2086
cc $san -o "$tmp/consumer_pc" "$src/tests/install/consumer/main.c" \
  $(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs nanostage) || fail "pkg-config build"
test "$("$tmp/consumer_pc")" = "rest scan_work" || fail "pkg-config consumer output"

rm -rf "$tmp"
echo "test_install: installed, moved, simulated, S0, stock lua5.4, env, man page, find_package, pkg-config: ok"
