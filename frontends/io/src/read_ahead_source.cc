// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/read_ahead_source.h"

#include <stdexcept>

namespace mbfuse {

ReadAheadSource::ReadAheadSource(std::unique_ptr<FrameSource> source, int frames)
    : source_(std::move(source)), capacity_(frames) {
  if (!source_)
    throw std::invalid_argument("ReadAheadSource: no source");
  if (frames < 1)
    throw std::invalid_argument("ReadAheadSource: read ahead at least one frame");
  groundtruth_ = source_->groundtruth();
  description_ = source_->description();
  reader_ = std::thread(&ReadAheadSource::ReadLoop, this);
}

ReadAheadSource::~ReadAheadSource() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

void ReadAheadSource::ReadLoop() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || static_cast<int>(ready_.size()) < capacity_; });
      if (stop_)
        return;
    }
    Item item;
    try {
      item.result = source_->Next();
    } catch (...) {
      item.error = std::current_exception();
    }
    const bool last = item.error || item.result.status == FrameStatus::kEnd;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ready_.push_back(std::move(item));
      finished_ = last;
    }
    changed_.notify_all();
    if (last)
      return;
  }
}

bool ReadAheadSource::Ready() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return !ready_.empty() || finished_;
}

FrameResult ReadAheadSource::Next() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || finished_; });
  if (ready_.empty())
    return FrameResult{};  // After the end (or an error) every call is the end again.
  Item item = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  changed_.notify_all();
  if (item.error)
    std::rethrow_exception(item.error);
  return std::move(item.result);
}

}  // namespace mbfuse
