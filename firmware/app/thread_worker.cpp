#include "firmware/app/thread_worker.hpp"

namespace sb::fw::app {

ThreadWorker::ThreadWorker() : thread_([this] { loop(); }) {}

ThreadWorker::~ThreadWorker() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

bool ThreadWorker::start(hal::BackgroundJob& job) {
  if (!idle()) return false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    idle_.store(false, std::memory_order_relaxed);
  }
  wake_.notify_one();
  return true;
}

void ThreadWorker::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || job_ != nullptr; });
    if (job_ != nullptr) {
      hal::BackgroundJob* job = job_;
      job_ = nullptr;
      lock.unlock();
      job->run();
      idle_.store(true, std::memory_order_release);
      lock.lock();
      continue;  // a stop asked meanwhile is seen at the next wait
    }
    if (stop_) return;
  }
}

}  // namespace sb::fw::app
