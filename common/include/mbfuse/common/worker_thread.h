// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace mbfuse {

/// One thread that runs one task at a time for its owner: the pipeline tracks the model on it
/// while the odometry runs on the caller's thread. Start() hands a task over and returns; Wait()
/// returns when it is done and rethrows what it threw. The thread waits on a condition variable
/// between tasks, so an idle worker costs nothing.
class WorkerThread {
 public:
  WorkerThread();
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  /// Throws std::logic_error if the previous task has not been waited for.
  void Start(std::function<void()> task);
  /// Blocks until the task is done; a no-op when none runs.
  void Wait();

 private:
  void Loop();

  std::mutex mutex_;
  std::condition_variable changed_;
  std::function<void()> task_;
  bool busy_ = false;  // From Start() to the end of the task.
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace mbfuse
