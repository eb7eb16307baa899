#!/bin/sh
# Builds the Debian package (cpack -G DEB), installs it with apt (which checks
# its declared dependencies), runs the main job and a stock lua5.4 from /usr,
# and removes it again (docs/INSTALL.md). Needs root: exit 77 (skipped)
# otherwise, and when a nanostage package is installed already.
#   test_deb.sh BUILD_DIR SOURCE_DIR TMP_DIR
set -eu
build=$1 tmp=$3
skip() { echo "test_deb: skipped: $*"; exit 77; }
fail() { echo "test_deb: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || skip "installing a .deb needs root (CI runs as root)"
command -v dpkg-shlibdeps >/dev/null || skip "dpkg-shlibdeps (dpkg-dev, in .ci/packages-ci) is not installed"
rm -rf "$tmp"
mkdir -p "$tmp/work"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1 || fail "cpack: $(cat "$tmp/cpack.log")"
deb=$(ls "$tmp"/pkg/nanostage_*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for d in libsundials-cvodes lua-cjson libyaml plplot-driver-cairo; do
  case $depends in *"$d"*) ;; *) fail "$deb does not depend on $d (Depends: $depends)" ;; esac
done

# one such test at a time on a machine (other build trees run it too)
exec 9>/tmp/nanostage-test-deb.lock
flock 9
if dpkg -s nanostage >/dev/null 2>&1; then skip "a nanostage package is installed already (not touched)"; fi
trap 'dpkg -r nanostage >/dev/null 2>&1 || true' EXIT
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -o DPkg::Lock::Timeout=300 "$deb" \
  >"$tmp/apt.log" 2>&1 || fail "apt-get install: $(cat "$tmp/apt.log")"
cd "$tmp/work"
env -u NANOSTAGE_ROOT -u LUA_PATH -u LUA_CPATH /usr/bin/nanostage run /usr/share/nanostage/examples/htype_baseline.lua \
  -o "$tmp/work/htype_baseline" >"$tmp/run.log" 2>&1 || fail "the main job from /usr: $(cat "$tmp/run.log")"
test -s "$tmp/work/htype_baseline/summary.json" || fail "the main job wrote no summary.json"
env -u LUA_PATH -u LUA_CPATH lua5.4 -e "assert(require('nanostage').library.root() == '/usr/share/nanostage')" \
  || fail "a stock lua5.4 does not find the installed package"
test -s /usr/share/man/man1/nanostage.1 || fail "no man page"
dpkg -r nanostage >/dev/null
rm -rf "$tmp"
echo "test_deb: $(basename "$deb") (Depends: $depends) installed, main job run from /usr, removed: ok"
