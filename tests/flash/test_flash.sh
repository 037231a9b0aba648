#!/usr/bin/env bash
# test_flash.sh BUILD_DIR PROTOCOL_GEN: `superball flash` end to end, inside tools/vcan-sandbox
# (vcan0). A real OpenSSH server on loopback (a throwaway key, a port of its own) stands for the
# boards; each board is a directory, and its systemctl is tests/flash/fake-systemctl, which runs
# the active release's strut-fw on vcan0. Cases: a normal flash verified over the bus, the wrong
# architecture, a corrupt package, an interrupted copy, a run killed mid-copy, a version that never
# reports (rolled back), on the bus one that reports another pool than its manifest (rolled back),
# re-flashing the installed version, a user's own ssh master, no socket for
# ours, a test-key package refused without --allow-test-key (every other case passes it: this
# build's packages all trust its test key), and all six boards one after another (verified on the bus too); each flash over one ssh
# connection.
set -euo pipefail
build="$1"
export SUPERBALL_PROTOCOL_GEN="$2"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
flash="$src/tools/flash/superball-flash"
t="$(mktemp -d /tmp/test_flash.XXXXXX)"
sshd_pid=""
cleanup() {
  for p in "$t"/board*/run/*.pid; do [ -f "$p" ] && kill "$(cat "$p")" 2>/dev/null || true; done
  [ -S "$t/user.sock" ] && ssh -o ControlPath="$t/user.sock" -O exit board 2>/dev/null || true
  [ -n "$sshd_pid" ] && kill "$sshd_pid" 2>/dev/null || true
  rm -rf "$t"
}
trap cleanup EXIT
fail() {
  echo "test_flash: FAIL: $*" >&2
  [ -f "$t/sshd.log" ] && tail -n 5 "$t/sshd.log" >&2
  exit 1
}
pass() { echo "test_flash: ok: $*"; }
ip link set lo up 2>/dev/null || true
# With vcan0 (inside tools/vcan-sandbox) strut-fw runs and flashes are verified on the bus;
# without, the same cases run with the stand-in systemctl's placeholder and without --bus.
bus=1
ip link show vcan0 >/dev/null 2>&1 || bus=0

# --- packages: the build's, and variants made from it ------------------------------------------
cpack --config "$build/CPackConfig.cmake" -B "$t/pkg" >"$t/cpack.log" 2>&1 || { cat "$t/cpack.log"; fail "cpack"; }
good="$(ls "$t"/pkg/strut-fw_*.deb)"
arch="$(dpkg-deb -f "$good" Architecture)"
version="$(dpkg-deb -f "$good" Version)"
# variant NAME VERSION ARCH [BINARY [MANIFEST_SED]]: the good package with another version,
# architecture or binary; its manifest made consistent again (a well-formed package, only
# different), then edited by MANIFEST_SED if given.
variant() {
  local d="$t/var-$1"
  dpkg-deb -R "$good" "$d"
  [ -z "${4:-}" ] || install -m 755 "$4" "$d/usr/bin/strut-fw"
  local m="$d/usr/share/superball/strut-fw.manifest"
  sed -i "s/^firmware_version: .*/firmware_version: $2/; s/^architecture: .*/architecture: $3/" "$m"
  [ -z "${5:-}" ] || sed -i "$5" "$m"
  sed -i "s/^binary_sha256: .*/binary_sha256: $(sha256sum "$d/usr/bin/strut-fw" | cut -d' ' -f1)/" "$m"
  sed -i "s/^Version: .*/Version: $2/; s/^Architecture: .*/Architecture: $3/" "$d/DEBIAN/control"
  (cd "$d" && find usr etc lib -type f -exec md5sum {} + >DEBIAN/md5sums)
  dpkg-deb -b --root-owner-group "$d" "$t/$1.deb" >/dev/null
}
# The release a board ran before: the same strut-fw under an older version name.
variant old "0.0.9+old" "$arch"
other_arch=arm64
[ "$arch" = arm64 ] && other_arch=armhf
variant wrongarch "$version" "$other_arch"
# A release that starts but never sends a frame (without a bus: one that does not start).
if [ "$bus" = 1 ]; then
  printf '#!/bin/sh\nexec sleep 600\n' >"$t/silent-fw"
  silent_step="step verify"
else
  printf '#!/bin/sh\nexit 1\n' >"$t/silent-fw"
  silent_step="step switch"
fi
variant silent "0.2.0+silent" "$arch" "$t/silent-fw"
# A release that reports, but not what its manifest promises: the real binary, the manifest's
# pool CRC another one. Only the bus check can tell.
good_crc="$(dpkg-deb --fsys-tarfile "$good" | tar -xO ./usr/share/superball/strut-fw.manifest |
  sed -n 's/^pool_crc32: //p')"
liar_crc="$(printf '0x%08x' $(( (good_crc ^ 0x5a) & 0xffffffff )))"
variant liar "0.2.1+liar" "$arch" "" "s/^pool_crc32: .*/pool_crc32: $liar_crc/"
# The build's packages trust its test key; for the refusal (host run only, below) one that trusts
# a robot's key (for the other architecture, so that the board's own check stops it), and one
# whose manifest does not say.
grep -qx 'robot_test_key: yes' "$t/var-old/usr/share/superball/strut-fw.manifest" ||
  fail "the test-key package's manifest does not say robot_test_key: yes"
if [ "$bus" = 0 ]; then
  variant robotkey "$version" "$other_arch" "" "s/^robot_test_key: .*/robot_test_key: no/"
  variant nokeyfield "$version" "$arch" "" "/^robot_test_key: /d"
fi
cp "$good" "$t/corrupt.deb"
size="$(stat -c %s "$good")"
printf 'garbage!' | dd of="$t/corrupt.deb" bs=1 seek=$((size / 2)) conv=notrunc status=none

# --- the boards' ssh server ----------------------------------------------------------------------
mkdir -p "$t/fakebin" /run/sshd
cp "$src/tests/flash/fake-systemctl" "$t/fakebin/systemctl"
ssh-keygen -q -t ed25519 -N '' -f "$t/hostkey"
ssh-keygen -q -t ed25519 -N '' -f "$t/key"
# The board account's home is an empty directory: Debian's bash, started by sshd, reads ~/.bashrc
# even for `bash -c`, and this machine's root one (pyenv init) cost 0.25 s a session on the host
# and 6 s under user-mode-linux, which a board's does not.
mkdir "$t/home"
env_opts="environment=\"HOME=$t/home\",environment=\"PATH=$t/fakebin:/usr/sbin:/usr/bin:/sbin:/bin\",environment=\"FAKE_SYSTEMCTL_NO_CAN=$((1 - bus))\""
# sshd gives a session a fresh environment: the sandbox's glibc settings (tools/vcan-sandbox,
# GLIBC_TUNABLES where the host's XSAVE state is too large for user-mode-linux) must be passed on,
# or every command the session runs dies on a signal.
[ -z "${GLIBC_TUNABLES:-}" ] || env_opts+=",environment=\"GLIBC_TUNABLES=$GLIBC_TUNABLES\""
echo "$env_opts $(cat "$t/key.pub")" >"$t/authorized_keys"
port=$((20000 + RANDOM % 20000))
cat >"$t/sshd_config" <<CONF
Port $port
ListenAddress 127.0.0.1
HostKey $t/hostkey
AuthorizedKeysFile $t/authorized_keys
PermitUserEnvironment yes
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
PidFile $t/sshd.pid
CONF
/usr/sbin/sshd -D -e -f "$t/sshd_config" 2>"$t/sshd.log" &
sshd_pid=$!
user="$(id -un)"
key_opts=(--port "$port" --identity "$t/key" --ssh-option "UserKnownHostsFile=$t/known_hosts"
  --ssh-option StrictHostKeyChecking=accept-new --timeout 5)
opts=("${key_opts[@]}" --allow-test-key)
[ "$bus" = 1 ] && opts+=(--bus vcan0)
done_how="restarted"
[ "$bus" = 1 ] && done_how="verified on vcan0"
test_ssh=(ssh -p "$port" -i "$t/key" -o BatchMode=yes -o UserKnownHostsFile="$t/known_hosts"
  -o StrictHostKeyChecking=accept-new)
for _ in $(seq 50); do
  "${test_ssh[@]}" "$user@127.0.0.1" true 2>/dev/null && break
  sleep 0.1
done
# A flash holds one ssh connection per board (its master) and closes it when that board is done:
# the connections the sshd accepted since BEFORE, all closed again within 5 s.
accepted() { grep -c '^Accepted publickey' "$t/sshd.log" || true; }
connections_since() { # connections_since BEFORE WHAT EXPECTED
  local n=$(($(accepted) - $1))
  [ "$n" = "$3" ] || fail "$2 opened $n ssh connections, not $3"
  for _ in $(seq 50); do
    [ "$(accepted)" = "$(grep -c '^Disconnected from user' "$t/sshd.log" || true)" ] && return 0
    sleep 0.1
  done
  fail "$2 left an ssh connection open"
}

# new_board N: a board directory with its settings (vcan0) and the old release active.
new_board() {
  local b="$t/board$1"
  mkdir -p "$b/etc/superball"
  printf 'SUPERBALL_STRUT_ID=%s\nSUPERBALL_CAN_IFACE=vcan0\n' \
    "$1" >"$b/etc/superball/strut.conf"
  "$flash" --host "$user@127.0.0.1" --strut "$1" --board-root "$b" "${opts[@]}" "$t/old.deb" \
    >"$t/setup$1.log" 2>&1 || { cat "$t/setup$1.log"; fail "installing the old release on board $1"; }
}
# clone_board N: board N as new_board would leave it, copied from board 0's first state (a flash
# costs ~8 s under user-mode-linux), its own settings and its unit started.
clone_board() {
  local b="$t/board$1"
  cp -a "$t/board-old" "$b"
  printf 'SUPERBALL_STRUT_ID=%s\nSUPERBALL_CAN_IFACE=vcan0\n' \
    "$1" >"$b/etc/superball/strut.conf"
  SUPERBALL_BOARD_ROOT="$b" FAKE_SYSTEMCTL_NO_CAN=$((1 - bus)) "$t/fakebin/systemctl" restart "strut-fw@$1" ||
    fail "starting strut-fw on board $1"
}
active() { basename "$(readlink "$t/board$1/var/lib/superball/current")"; }
pid() { cat "$t/board$1/run/strut-fw@$1.pid"; }
run_flash() { # run_flash N PACKAGE [OPTION...]: flash board N, output in $t/out, status in $rc
  rc=0
  "$flash" --host "$user@127.0.0.1" --strut "$1" --board-root "$t/board$1" "${opts[@]}" "${@:3}" \
    "$2" >"$t/out" 2>&1 || rc=$?
  cat "$t/out"
}

new_board 0
[ "$(active 0)" = "0.0.9+old" ] || fail "the old release is not active on board 0"
cp -a "$t/board0" "$t/board-old"
rm -rf "$t/board-old/run" "$t/board-old/var/lib/superball/strut0"
old_pid="$(pid 0)"

# Refusals and the interrupted copy do not depend on the bus: the host run (flash.loopback) has
# them, the sandbox run (vcan.flash, where each SSH session costs seconds) only the bus cases.
if [ "$bus" = 0 ]; then
# Wrong architecture and a corrupt package: refused before anything is copied.
run_flash 0 "$t/wrongarch.deb"
[ "$rc" -ne 0 ] && grep -q "step check failed: package is for $other_arch" "$t/out" || fail "wrong architecture not refused"
run_flash 0 "$t/corrupt.deb"
[ "$rc" -ne 0 ] && grep -q "step check failed" "$t/out" || fail "corrupt package not refused"
[ -z "$(ls -A "$t/board0/var/lib/superball/incoming" 2>/dev/null)" ] || fail "a refused package was copied"
[ "$(active 0)" = "0.0.9+old" ] && [ "$(pid 0)" = "$old_pid" ] || fail "a refused package touched the board"
pass "wrong architecture and corrupt package refused before copying"

# The build's test key: refused in one line before the board is reached, unless allowed; so is a
# manifest that does not say which key. One that trusts a robot's key passes on to the board.
before="$(accepted)"
for pkg in "$good" "$t/nokeyfield.deb"; do
  rc=0
  "$flash" --host "$user@127.0.0.1" --strut 0 --board-root "$t/board0" "${key_opts[@]}" "$pkg" \
    >"$t/out" 2>&1 || rc=$?
  cat "$t/out"
  [ "$rc" -ne 0 ] && [ "$(wc -l <"$t/out")" = 1 ] &&
    grep -q "step check failed: .*\(TEST KEY\|whether it trusts a test key\).*--allow-test-key" "$t/out" ||
    fail "$(basename "$pkg") was not refused for its key without --allow-test-key"
done
connections_since "$before" "a refused test-key package" 0
[ "$(active 0)" = "0.0.9+old" ] && [ "$(pid 0)" = "$old_pid" ] || fail "a refused test-key package touched the board"
rc=0
"$flash" --host "$user@127.0.0.1" --strut 0 --board-root "$t/board0" "${key_opts[@]}" \
  "$t/robotkey.deb" >"$t/out" 2>&1 || rc=$?
cat "$t/out"
[ "$rc" -ne 0 ] && grep -q "step check failed: package is for $other_arch" "$t/out" ||
  fail "a robot-key package did not pass the key check without --allow-test-key"
pass "a test-key package is refused without --allow-test-key, a robot-key one is not"

# An interrupted copy: the connection breaks after 4 KiB of the package.
cat >"$t/ssh-breaks" <<'SH'
#!/usr/bin/env bash
case "${*: -1}" in *"cat >"*) head -c 4096 | ssh "$@"; exit 255 ;; esac
exec ssh "$@"
SH
chmod +x "$t/ssh-breaks"
SUPERBALL_FLASH_SSH="$t/ssh-breaks" run_flash 0 "$good"
[ "$rc" -ne 0 ] && grep -q "step" "$t/out" || fail "an interrupted copy was not reported"
[ "$(active 0)" = "0.0.9+old" ] && [ "$(pid 0)" = "$old_pid" ] && kill -0 "$old_pid" ||
  fail "after an interrupted copy the old release is not the one running"
[ ! -d "$t/board0/var/lib/superball/releases/$version" ] || fail "a partial copy was installed"
pass "interrupted copy: the old release stays active ($(grep -o 'step [a-z]* failed' "$t/out"))"

# The run itself killed (SIGTERM during the copy): its ssh master is closed on the way out.
cat >"$t/ssh-term" <<'SH'
#!/usr/bin/env bash
case "${*: -1}" in *"cat >"*) kill -TERM "$PPID"; sleep 1; exit 255 ;; esac
exec ssh "$@"
SH
chmod +x "$t/ssh-term"
before="$(accepted)"
SUPERBALL_FLASH_SSH="$t/ssh-term" run_flash 0 "$good"
[ "$rc" -eq 143 ] || fail "the killed run exited with $rc, not 143 (SIGTERM)"
[ "$(active 0)" = "0.0.9+old" ] && [ "$(pid 0)" = "$old_pid" ] || fail "a killed run touched the active release"
connections_since "$before" "the killed run" 1
pass "a run killed during the copy closes its ssh connection"
fi

# A release that never reports on the bus: rolled back, still on the connection it started with
# (its master outlives the verify wait).
before="$(accepted)"
run_flash 0 "$t/silent.deb"
[ "$rc" -ne 0 ] && grep -q "$silent_step" "$t/out" && grep -q "rolled back to 0.0.9+old" "$t/out" ||
  fail "a silent release was not rolled back"
[ "$(active 0)" = "0.0.9+old" ] && kill -0 "$(pid 0)" || fail "after the rollback the old release is not running"
connections_since "$before" "the rolled-back flash" 1
pass "a release that never reports ($silent_step) is rolled back"

if [ "$bus" = 1 ]; then
  # A release that reports another pool than its manifest's: rolled back too.
  run_flash 0 "$t/liar.deb"
  [ "$rc" -ne 0 ] && grep -q "step verify" "$t/out" && grep -q "rolled back to 0.0.9+old" "$t/out" ||
    fail "a release reporting another pool than its manifest was not rolled back: $(cat "$t/out")"
  [ "$(active 0)" = "0.0.9+old" ] && kill -0 "$(pid 0)" || fail "after that rollback the old release is not running"
  pass "a release that reports another pool than its manifest promises is rolled back"
fi

# The normal flash, verified over the bus.
before="$(accepted)"
start="$(date +%s.%N)"
run_flash 0 "$good"
one_s="$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')"
[ "$rc" -eq 0 ] && grep -q "$done_how" "$t/out" || fail "the normal flash failed"
[ "$(active 0)" = "$version" ] || fail "the new release is not active"
connections_since "$before" "the normal flash" 1
pass "normal flash ($done_how) in $one_s s, over one ssh connection"

# Re-flashing the installed version does nothing.
before="$(pid 0)"
run_flash 0 "$good"
[ "$rc" -eq 0 ] && grep -q "already installed" "$t/out" && [ "$(pid 0)" = "$before" ] ||
  fail "re-flashing the same version was not a no-op"
pass "re-flashing the installed version does nothing"

if [ "$bus" = 0 ]; then
# A master of the user's own (--ssh-option ControlPath=...): the flash goes through it, opens no
# connection of its own and leaves that master open.
"${test_ssh[@]}" -M -N -f -o ControlPath="$t/user.sock" "$user@127.0.0.1" </dev/null >/dev/null 2>&1 ||
  fail "starting the user's ssh master"
before="$(accepted)"
run_flash 0 "$good" --ssh-option "ControlPath=$t/user.sock"
[ "$rc" -eq 0 ] && grep -q "already installed" "$t/out" || fail "a flash through the user's master failed"
[ "$(accepted)" = "$before" ] || fail "with the user's ControlPath the flash opened a connection of its own"
ssh -o ControlPath="$t/user.sock" -O check board 2>/dev/null || fail "the flash closed the user's ssh master"
ssh -o ControlPath="$t/user.sock" -O exit board 2>/dev/null
pass "a user's own ControlPath is used and left open"

# No socket possible where the master's would go (a path too long for a Unix socket): the flash
# says so once and connects once per step (info, copy, install, activate, prune).
long="$t/$(printf 'r%.0s' $(seq 100))"
mkdir "$long"
before="$(accepted)"
XDG_RUNTIME_DIR="$long" run_flash 0 "$t/old.deb"
[ "$rc" -eq 0 ] && grep -q "cannot share one ssh connection" "$t/out" && [ "$(active 0)" = "0.0.9+old" ] ||
  fail "without a socket for the master the flash failed"
connections_since "$before" "the flash without a master" 5
pass "without a socket for the master: one connection per step"
fi

# Six boards on the old release, flashed one after another (with the bus, each verified by its own
# strut's frames); the hosts file's third column is the test's board root.
kill "$(pid 0)"; rm -rf "$t/board0"
: >"$t/hosts"
for n in 0 1 2 3 4 5; do
  clone_board "$n"
  echo "$n $user@127.0.0.1 $t/board$n" >>"$t/hosts"
done
before="$(accepted)"
start="$(date +%s.%N)"
rc=0
"$flash" --all --hosts "$t/hosts" "${opts[@]}" "$good" >"$t/out" 2>&1 || rc=$?
six_s="$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')"
cat "$t/out"
[ "$rc" -eq 0 ] && grep -q "all 6 boards flashed" "$t/out" || fail "flashing six boards failed"
for n in 0 1 2 3 4 5; do
  [ "$(active "$n")" = "$version" ] || fail "board $n not on $version"
  grep -q "(strut $n): 0.0.9+old -> $version, $done_how" "$t/out" || fail "board $n was not $done_how"
done
connections_since "$before" "flashing six boards" 6
pass "six boards flashed one after another ($done_how) in $six_s s"

if [ "$bus" = 0 ]; then
# --all stops at the first failure: board 0 fails (silent release), 1..5 untouched.
rc=0
"$flash" --all --hosts "$t/hosts" "${opts[@]}" "$t/silent.deb" >"$t/out" 2>&1 || rc=$?
cat "$t/out"
[ "$rc" -ne 0 ] && grep -q "stopped at strut 0" "$t/out" || fail "--all did not stop at the first failure"
[ "$(active 1)" = "$version" ] || fail "--all touched board 1 after board 0 failed"
pass "--all stops at the first failure"
fi
echo "test_flash: package $(basename "$good") $(stat -c %s "$good") bytes; one board $one_s s, six $six_s s"
