// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// Reads (and decodes) the next frames of another source on its own thread, while the current one
/// is processed. The frames, skips and end come out in the source's order, unchanged, so a run
/// gives the same results with or without it; only the waiting moves off the processing thread.
/// An exception the source throws from Next() comes out of the Next() call at the same place in
/// the order. Decoding a recorded frame's two PNGs costs 10-15 ms (benchmarks/README.md), as
/// much as the rest of a frame.
class ReadAheadSource : public FrameSource {
 public:
  /// Keeps up to `frames` frames read ahead (>= 1).
  ReadAheadSource(std::unique_ptr<FrameSource> source, int frames);
  ~ReadAheadSource() override;
  ReadAheadSource(const ReadAheadSource&) = delete;
  ReadAheadSource& operator=(const ReadAheadSource&) = delete;

  FrameResult Next() override;
  /// Whether Next() would return at once (a result is read; for a live device, a frame came).
  bool Ready();
  const PinholeCamera& camera() const override { return source_->camera(); }
  int size() const override { return source_->size(); }
  std::vector<StampedPose> groundtruth() const override { return groundtruth_; }
  std::string description() const override { return description_; }

 private:
  struct Item {
    FrameResult result;
    std::exception_ptr error;
  };
  void ReadLoop();

  std::unique_ptr<FrameSource> source_;
  const int capacity_;
  // Read before the thread starts: the source is not asked anything else while it reads.
  std::vector<StampedPose> groundtruth_;
  std::string description_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> ready_;
  bool stop_ = false;
  bool finished_ = false;  // The thread has queued the end (or an error) and returned.
  std::thread reader_;
};

}  // namespace mbfuse
