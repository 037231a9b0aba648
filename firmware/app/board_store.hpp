#pragma once
// The policy store strut-fw runs on, chosen once at start: none without --store (the built-in
// pool; no safety record, so the board stays stopped unless --volatile-safety keeps it in RAM),
// the directory's FilePolicyStore, or, when that cannot be opened (read-only, unreadable,
// missing), an unavailable store: the board cannot keep its e-stop latch, so it stays stopped,
// with kFaultPoolInvalid set, after one line on `log` saying why.
#include <cstdio>
#include <memory>

#include "firmware/app/null_policy_store.hpp"
#include "firmware/app/unavailable_policy_store.hpp"
#include "hal/linux/file_policy_store.hpp"

namespace sb::fw::app {

class BoardStore {
 public:
  BoardStore(const char* store_dir, bool volatile_safety, std::FILE* log);
  hal::PolicyStore& store() { return *store_; }

 private:
  std::unique_ptr<hal::FilePolicyStore> file_;
  NullPolicyStore none_;
  UnavailablePolicyStore unavailable_;
  hal::PolicyStore* store_ = &none_;
};

}  // namespace sb::fw::app
