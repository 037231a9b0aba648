#pragma once
// The C++ source of the built-in pool table (the definitions behind policies/generated_pool.hpp).
#include <string>
#include <string_view>

#include "policies/pool_file.hpp"

namespace sb::policies {

// Every target is written as a hex-float literal, so the compiled table is bit-identical to the
// pool that load_pool_file() returns for the same file. `source_label` names the pool file in the
// table's comment and in kBuiltinPoolSource.
std::string emit_builtin_pool_cpp(const PoolFile& file, std::string_view source_label);

}  // namespace sb::policies
