# Debian packages the project builds, tests and plots with. Only missing ones are installed:
# as root directly, otherwise through sudo. Then the npm packages of package-lock.json (three.js
# for `superball replay`), when node_modules/ lacks them.
superball_packages=(
  cmake ninja-build g++ pkg-config
  libbullet-dev libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libtbb-dev libsodium-dev
  gnuplot-nox python3-canmatrix jq
  user-mode-linux kmod can-utils iproute2 procps
  clang-format clang-tidy
  # The fuzz preset: clang with libFuzzer and the sanitizers' runtimes.
  clang-14 libclang-rt-14-dev
  nodejs chromium
  # Strut board images: ARM Linux cross compilers, their libsodium, GoogleTest sources to build
  # for the target, qemu-user to run the tests; the bare-metal Cortex-M4F core and its emulator.
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf libsodium-dev:arm64 libsodium-dev:armhf
  googletest qemu-user
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  # Board packages and flashing: lintian checks the .deb; the flash test runs a real OpenSSH
  # server on loopback and flashes over the OpenSSH client.
  lintian openssh-client openssh-server
)

# npm ci installs exactly the lock file's versions (and checks their integrity hashes); CMake then
# checks the files it inlines (cmake/ThreeJs.cmake).
superball_install_npm() {
  local root
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
  local want have
  want="$(jq -r '.packages["node_modules/three"].version' "$root/package-lock.json")"
  have="$(jq -r '.version // empty' "$root/node_modules/three/package.json" 2>/dev/null || true)"
  [ "$want" = "$have" ] && return 0
  echo "superball: npm ci (three $want)" >&2
  if ! (cd "$root" && npm ci --no-audit --no-fund) >/tmp/superball-npm.log 2>&1; then
    tail -n 20 /tmp/superball-npm.log >&2
    echo "superball: npm ci failed (log: /tmp/superball-npm.log)" >&2
    exit 1
  fi
}

superball_install_deps() {
  superball_install_debs
  superball_install_npm
}

superball_install_debs() {
  local missing=()
  local p
  local native
  native="$(dpkg --print-architecture)"
  for p in "${superball_packages[@]}"; do
    # A name without :arch means the machine's own architecture (or an "all" package); dpkg-query
    # lists every installed architecture of it, one line each.
    local want="(${native}|all)"
    [[ "$p" == *:* ]] && want="${p#*:}"
    if ! dpkg-query -W -f='${Status} ${Architecture}\n' "$p" 2>/dev/null |
      grep -Eqx "install ok installed $want"; then
      missing+=("$p")
    fi
  done
  # Debian's npm conflicts with a nodejs that brings its own (NodeSource's): ask for it only when
  # there is no npm at all.
  command -v npm >/dev/null || missing+=(npm)
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "superball: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  echo "superball: installing ${missing[*]}" >&2
  # Multiarch packages (name:arch) need their architecture known to dpkg before the update.
  local arch
  for arch in $(printf '%s\n' "${missing[@]}" | sed -n 's/^[^:]*:\(.*\)$/\1/p' | sort -u); do
    if ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
      "${sudo[@]}" dpkg --add-architecture "$arch"
    fi
  done
  # The package lists may be absent or stale on a fresh machine: refresh them once, first.
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null
  if ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/tmp/superball-apt.log 2>&1; then
    tail -n 20 /tmp/superball-apt.log >&2
    echo "superball: apt-get install failed (log: /tmp/superball-apt.log)" >&2
    exit 1
  fi
}
