#pragma once
// Work too slow for a 10 ms control cycle (a store write with its fsyncs, signature checks, a
// boot-pool selection after an activation: tens of milliseconds on a board's flash) runs away
// from the control step: the firmware hands a job over and polls for its end; it never waits.
// strut-fw passes a worker thread (firmware/app/thread_worker.hpp); tests and the in-process
// simulation, whose time is simulated, run the job inline.
namespace sb::hal {

class BackgroundJob {
 public:
  // Runs on the worker: touches only the job's own buffers and the store it was given.
  virtual void run() = 0;

 protected:
  ~BackgroundJob() = default;
};

class BackgroundWorker {
 public:
  // Starts job.run(); false (nothing started) while the last job has not returned.
  virtual bool start(BackgroundJob& job) = 0;
  // True once the job started last has returned, and before any was started. From then on its
  // results are visible to the caller.
  virtual bool idle() const = 0;

 protected:
  // Never deleted through this interface; a trivial destructor lets inline_worker() below be
  // constant-initialised, with no guard and no exit-time destructor (none exists without an OS).
  ~BackgroundWorker() = default;
};

// Runs the job inside start().
class InlineWorker final : public BackgroundWorker {
 public:
  bool start(BackgroundJob& job) override {
    job.run();
    return true;
  }
  bool idle() const override { return true; }
};

// One stateless InlineWorker for every user that was given no worker.
inline BackgroundWorker& inline_worker() {
  static constinit InlineWorker worker;
  return worker;
}

}  // namespace sb::hal
