#include "firmware/app/board_store.hpp"

namespace sb::fw::app {

BoardStore::BoardStore(const char* store_dir, bool volatile_safety, std::FILE* log)
    : none_(volatile_safety) {
  if (store_dir == nullptr) return;
  hal::FilePolicyStoreOpenResult opened = hal::FilePolicyStore::open(store_dir);
  if (opened.store) {
    file_ = std::move(opened.store);
    store_ = file_.get();
    return;
  }
  std::fprintf(log, "strut-fw: %s; running the built-in pool, stopped\n", opened.error.message());
  store_ = &unavailable_;
}

}  // namespace sb::fw::app
