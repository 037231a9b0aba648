#pragma once
// The policy store strut-fw runs on, chosen once at start: none without --store (the built-in
// pool, no fault), the directory's FilePolicyStore, or, when that cannot be opened (read-only,
// unreadable, missing), an unavailable store: a board with a broken store still rolls, on its
// built-in pool, with kFaultPoolInvalid set, after one line on `log` saying why.
#include <cstdio>
#include <memory>

#include "firmware/app/null_policy_store.hpp"
#include "firmware/app/unavailable_policy_store.hpp"
#include "hal/linux/file_policy_store.hpp"

namespace sb::fw::app {

class BoardStore {
 public:
  BoardStore(const char* store_dir, std::FILE* log);
  hal::PolicyStore& store() { return *store_; }

 private:
  std::unique_ptr<hal::FilePolicyStore> file_;
  NullPolicyStore none_;
  UnavailablePolicyStore unavailable_;
  hal::PolicyStore* store_ = &none_;
};

}  // namespace sb::fw::app
