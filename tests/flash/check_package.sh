#!/usr/bin/env bash
# check_package.sh BUILD_DIR DEB_ARCH TEST_KEY: builds the strut-fw package of BUILD_DIR with CPack
# and checks it: architecture, the conffile, the unit (its store directory made by systemd), the
# manifest against the binary it holds and its robot_test_key against TEST_KEY (yes: the build
# trusts its generated test key), and lintian (every tag but the justified ones fails the test).
set -euo pipefail
build="$1"
arch="$2"
test_key="$3"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
fail() { echo "check_package: $*" >&2; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$out" >"$out/cpack.log" 2>&1 ||
  { cat "$out/cpack.log" >&2; fail "cpack failed"; }
debs=("$out"/strut-fw_*_"$arch".deb)
[ -f "${debs[0]}" ] || fail "no strut-fw_*_$arch.deb in $out"
deb="${debs[0]}"

[ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] || fail "Architecture is not $arch"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx /etc/superball/strut.conf ||
  fail "/etc/superball/strut.conf is not a conffile"
mkdir "$out/root"
dpkg-deb -x "$deb" "$out/root"
r="$out/root"
for f in usr/bin/strut-fw lib/systemd/system/strut-fw@.service etc/superball/strut.conf \
  usr/share/superball/strut-fw.manifest usr/share/doc/strut-fw/copyright; do
  [ -e "$r/$f" ] || fail "package lacks /$f"
done
unit="$r/lib/systemd/system/strut-fw@.service"
grep -q '^Restart=on-failure$' "$unit" || fail "unit does not restart on failure"
grep -q '^WatchdogSec=' "$unit" || fail "unit has no watchdog"
grep -q -- '--strut %i' "$unit" || fail "unit does not pass its instance as the strut id"
# The store strut-fw is given must exist before it starts (strut-fw does not make it): the unit's
# StateDirectory= is exactly that directory, below /var/lib.
store="$(sed -n 's/^ExecStart=.* --store \([^ ]*\).*/\1/p' "$unit")"
[ -n "$store" ] || fail "unit passes no --store"
state_dirs="$(sed -n 's/^StateDirectory=//p' "$unit")"
[[ " $state_dirs " == *" ${store#/var/lib/} "* ]] && [[ "$store" == /var/lib/* ]] ||
  fail "unit's --store $store is not one of its StateDirectory= ($state_dirs)"
grep -qx 'StateDirectoryMode=0700' "$unit" || fail "unit's store is not StateDirectoryMode=0700"
for key in SUPERBALL_STRUT_ID SUPERBALL_CAN_IFACE SUPERBALL_DRIVE_ARGS; do
  grep -q "^$key=" "$r/etc/superball/strut.conf" || fail "strut.conf lacks $key"
done

m="$r/usr/share/superball/strut-fw.manifest"
field() { sed -n "s/^$1: //p" "$m"; }
[ "$(field architecture)" = "$arch" ] || fail "manifest architecture is not $arch"
[ "$(field binary_sha256)" = "$(sha256sum "$r/usr/bin/strut-fw" | cut -d' ' -f1)" ] ||
  fail "manifest SHA-256 is not the packaged binary's"
[ "$(dpkg-deb -f "$deb" Version)" = "$(field firmware_version)" ] ||
  fail "package version is not the firmware version"
for key in firmware_version target pool_version pool_crc32 pool_signer bus_firmware_version \
  robot_key_id; do
  [ -n "$(field "$key")" ] || fail "manifest lacks $key"
done
[ "$(field robot_test_key)" = "$test_key" ] ||
  fail "manifest says robot_test_key: '$(field robot_test_key)', the build's is '$test_key'"

if command -v lintian >/dev/null; then
  # no-manual-page: strut-fw --help is its reference, and the board has no man.
  tags="$(lintian --suppress-tags no-manual-page "$deb" 2>/dev/null || true)"
  [ -z "$tags" ] || fail "lintian: $tags"
else
  fail "lintian is not installed (tools/lib/deps.sh installs it)"
fi
echo "check_package: $(basename "$deb"): $(stat -c %s "$deb") bytes, lintian clean"
