#pragma once
// hal::BackgroundWorker on one thread of its own: strut-fw's store writes and signature checks
// (the upload's record, the signed commands) run here, so the control loop never waits for
// flash. The app layer may own a thread; the firmware core stays thread-free and only polls
// idle(). One job at a time, no queue, no allocation after construction.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "hal/background_worker.hpp"

namespace sb::fw::app {

class ThreadWorker final : public hal::BackgroundWorker {
 public:
  ThreadWorker();
  ~ThreadWorker();  // waits for a running job, then ends the thread
  ThreadWorker(const ThreadWorker&) = delete;
  ThreadWorker& operator=(const ThreadWorker&) = delete;

  bool start(hal::BackgroundJob& job) override;
  bool idle() const override { return idle_.load(std::memory_order_acquire); }

 private:
  void loop();

  std::mutex mutex_;
  std::condition_variable wake_;
  hal::BackgroundJob* job_ = nullptr;  // guarded by mutex_
  bool stop_ = false;                  // guarded by mutex_
  // Released by the worker after the job returned, acquired by idle(): the job's writes are
  // visible to whoever saw idle() true.
  std::atomic<bool> idle_{true};
  std::thread thread_;
};

}  // namespace sb::fw::app
