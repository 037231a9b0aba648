# shellcheck shell=bash
# The policy store's activation marker as FilePolicyStore writes it (hal/linux/
# file_policy_store.hpp), for the vcan test scripts that lay out a store by hand.

# write_marker FILE ORDER: ORDER is "0", "1", "1 0", "0 1" or "-" (nothing active).
write_marker() {
  # Debian's python3: a version manager's shim takes seconds to start in the sandbox.
  /usr/bin/python3 -c 'import sys, zlib; o = sys.argv[2]; open(sys.argv[1], "w").write(
    "%s crc32=%08x\n" % (o, zlib.crc32(o.encode())))' "$1" "$2"
}
