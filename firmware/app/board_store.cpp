#include "firmware/app/board_store.hpp"

namespace sb::fw::app {

BoardStore::BoardStore(const char* store_dir, std::FILE* log) {
  if (store_dir == nullptr) return;
  hal::FilePolicyStoreOpenResult opened = hal::FilePolicyStore::open(store_dir);
  if (opened.store) {
    file_ = std::move(opened.store);
    store_ = file_.get();
    return;
  }
  std::fprintf(log, "strut-fw: %s; running the built-in pool\n", opened.error.message());
  store_ = &unavailable_;
}

}  // namespace sb::fw::app
