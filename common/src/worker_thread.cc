// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/worker_thread.h"

#include <stdexcept>

namespace mbfuse {

WorkerThread::WorkerThread() : thread_(&WorkerThread::Loop, this) {}

WorkerThread::~WorkerThread() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void WorkerThread::Start(std::function<void()> task) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (busy_)
      throw std::logic_error("WorkerThread::Start: the previous task was not waited for");
    task_ = std::move(task);
    busy_ = true;
    error_ = nullptr;
  }
  changed_.notify_all();
}

void WorkerThread::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !busy_; });
  if (error_) {
    const std::exception_ptr error = error_;
    error_ = nullptr;
    std::rethrow_exception(error);
  }
}

void WorkerThread::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || (busy_ && task_); });
    if (stop_)
      return;
    std::function<void()> task = std::move(task_);
    task_ = nullptr;
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    changed_.notify_all();
  }
}

}  // namespace mbfuse
