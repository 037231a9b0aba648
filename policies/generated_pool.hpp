#pragma once
// The pool compiled into strut-fw. Its definition is generated at build time from the pool file
// SUPERBALL_POOL_FILE (default policies/pools/default.json) by superball-poolgen; link
// sb_builtin_pool. The board falls back to it whenever its policy store holds no valid pool.
#include "firmware/control/pool.hpp"

namespace sb::policies {

// Constant-initialised (it lives in read-only memory, no start-up code). Targets are the file's,
// quantised to 0.1 mm; crc32 is fw::pool_targets_crc32 of them, as the board reports it.
extern const fw::Pool kBuiltinPool;

// What the table was generated from, for version banners and logs. Defined in the generated
// source: a hand-written header cannot know them.
extern const char kBuiltinPoolSource[];  // the pool file, relative to the source tree if inside it
extern const char kBuiltinPoolDescription[];
extern const char kBuiltinPoolOriginKind[];  // "hand-written", "evolved", ...
// The key id (16 hex digits) of the signature the pool file carries, "" when it is unsigned. The
// built-in pool is trusted as part of the image either way; this says where it came from.
extern const char kBuiltinPoolSigner[];

}  // namespace sb::policies
