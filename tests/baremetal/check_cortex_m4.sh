#!/usr/bin/env bash
# check_cortex_m4.sh SOURCE_DIR BUILD_DIR: the cortex-m4 preset (the portable firmware core for a
# bare-metal Cortex-M4F) configures and builds into BUILD_DIR with -Werror; its image strut-m4.elf
# keeps newlib's malloc out, and, where qemu-system-arm is installed, runs on the MPS2 AN386 model
# and ends rolling with no fault. Prints the image's sizes and the measured step.
set -euo pipefail
src="$1"
build="$2"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake --preset cortex-m4 -S "$src" -B "$build" >"$build.configure.log" 2>&1 ||
    { tail -n 30 "$build.configure.log"; echo "cortex-m4: configure failed" >&2; exit 1; }
fi
cmake --build "$build" --parallel 2 >"$build.build.log" 2>&1 ||
  { grep -E 'error|undefined' "$build.build.log" | head -n 20; echo "cortex-m4: build failed" >&2; exit 1; }
elf="$build/firmware/baremetal/strut-m4.elf"
arm-none-eabi-size "$elf" "$build/firmware/libsb_firmware.a" "$build/firmware/drives/libsb_can_drives.a" |
  awk 'NR == 1 || /strut-m4/ {print} NR > 1 && !/strut-m4/ {t += $1; d += $2; b += $3}
       END {printf "core libraries (sb_firmware + sb_can_drives): text %d data %d bss %d\n", t, d, b}'
if arm-none-eabi-nm "$elf" | grep -Eq ' (malloc|_malloc_r|_sbrk|free)$'; then
  echo "cortex-m4: the image links a heap (malloc/sbrk)" >&2
  exit 1
fi
if ! command -v qemu-system-arm >/dev/null; then
  echo "cortex-m4: built; qemu-system-arm not installed, so not run"
  exit 0
fi
rc=0
out="$(timeout 60 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -serial none -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" 2>&1)" ||
  rc=$?
echo "$out"
if [ "$rc" -ne 0 ]; then
  echo "cortex-m4: strut-m4 did not end rolling without a fault (status $rc)" >&2
  exit 1
fi
grep -q '^strut-m4: instructions_per_step_mean [0-9]' <<<"$out"
