#!/usr/bin/env bash
# The board's half of `superball flash`, sent over SSH on standard input (bash -s -- ACTION ROOT ...).
# ROOT is the board's root: / on a board, a directory standing for it in tests/flash. Layout:
#   ROOT/var/lib/superball/releases/<firmware version>/   one extracted package per version
#   ROOT/var/lib/superball/current -> releases/<version>  the active one (switched atomically)
#   ROOT/usr/bin/strut-fw, ROOT/etc/systemd/system/strut-fw@.service   links through current
#   ROOT/etc/superball/strut.conf                         the board's settings, never overwritten
# Exit status: 0 done; 10 the copy is incomplete; 11 the extracted package is corrupt; 12 the unit
# did not come up; 2 usage.
set -euo pipefail
# Parsed whole before it runs: bash -s reads its script from the same standard input the commands
# below would otherwise eat from.
main() {
action="$1"
root="${2%/}"
base="$root/var/lib/superball"
# For a test's stand-in systemctl (tests/flash): which root it starts strut-fw in.
export SUPERBALL_BOARD_ROOT="$root"
say() { echo "board: $*" >&2; }

manifest_field() { sed -n "s/^$2: //p" "$1" 2>/dev/null; }

# Relative links, so that a ROOT other than / resolves inside itself.
switch_to() {
  ln -sfn "releases/$1" "$base/current.new"
  mv -T "$base/current.new" "$base/current"
}

restart_unit() {
  systemctl daemon-reload
  systemctl restart "strut-fw@$1"
  # A unit that dies at once (wrong binary, bad setting) shows here, before the bus is asked.
  sleep 0.5
  systemctl is-active --quiet "strut-fw@$1"
}

case "$action" in
  info)
    echo "arch=$(dpkg --print-architecture)"
    m="$base/current/usr/share/superball/strut-fw.manifest"
    echo "installed=$(manifest_field "$m" firmware_version)"
    echo "installed_sha256=$(manifest_field "$m" binary_sha256)"
    ;;
  install)
    part="$3" deb_sha256="$4" version="$5"
    if [ "$(sha256sum "$part" | cut -d' ' -f1)" != "$deb_sha256" ]; then
      rm -f "$part"
      say "the copied package is incomplete or damaged (SHA-256 differs)"
      exit 10
    fi
    dest="$base/releases/$version"
    rm -rf "$dest.new"
    mkdir -p "$dest.new"
    if ! dpkg-deb -x "$part" "$dest.new"; then
      rm -rf "$dest.new" "$part"
      say "the package does not extract"
      exit 11
    fi
    m="$dest.new/usr/share/superball/strut-fw.manifest"
    if [ "$(sha256sum "$dest.new/usr/bin/strut-fw" | cut -d' ' -f1)" != "$(manifest_field "$m" binary_sha256)" ]; then
      rm -rf "$dest.new" "$part"
      say "the extracted strut-fw does not match its manifest"
      exit 11
    fi
    rm -rf "$dest"
    mv -T "$dest.new" "$dest"
    rm -f "$part"
    mkdir -p "$root/usr/bin" "$root/etc/systemd/system" "$root/etc/superball"
    ln -sfn ../../var/lib/superball/current/usr/bin/strut-fw "$root/usr/bin/strut-fw"
    ln -sfn ../../../var/lib/superball/current/lib/systemd/system/strut-fw@.service \
      "$root/etc/systemd/system/strut-fw@.service"
    # A conffile: the package's copy only where the board has none.
    [ -e "$root/etc/superball/strut.conf" ] || cp "$dest/etc/superball/strut.conf" "$root/etc/superball/"
    ;;
  activate)
    version="$3" strut="$4"
    previous="$(readlink "$base/current" 2>/dev/null || true)"
    echo "previous=${previous#releases/}"
    switch_to "$version"
    restart_unit "$strut" || { say "strut-fw@$strut is not active after the restart"; exit 12; }
    ;;
  rollback)
    previous="$3" strut="$4"
    if [ -z "$previous" ]; then
      systemctl stop "strut-fw@$strut" || true
      rm -f "$base/current"
      say "no previous version: strut-fw@$strut stopped"
      exit 0
    fi
    switch_to "$previous"
    restart_unit "$strut" || { say "strut-fw@$strut is not active after the rollback"; exit 12; }
    ;;
  prune)
    # Keep the active and the previous release, so a rollback never needs the network.
    keep="$3"
    for d in "$base"/releases/*; do
      [ -d "$d" ] || continue
      n="$(basename "$d")"
      [ "$n" = "$keep" ] || [ "releases/$n" = "$(readlink "$base/current")" ] || rm -rf "$d"
    done
    ;;
  *)
    say "unknown action '$action'"
    exit 2
    ;;
esac
}
main "$@" </dev/null
