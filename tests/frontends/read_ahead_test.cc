// SPDX-License-Identifier: BSD-3-Clause
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "mbfuse/common/process_memory.h"
#include "mbfuse/common/worker_thread.h"
#include "mbfuse/io/read_ahead_source.h"

namespace mbfuse {
namespace {

// A scripted source: frames 0..n-1 with stamps 1000 * (i + 1), frame `skip` reported as
// skipped, and Next() throwing at `throw_at` (if >= 0). It counts calls, and each Next() takes
// `delay` so that the reader thread is seen to run ahead.
class ScriptedSource : public FrameSource {
 public:
  ScriptedSource(int frames, int skip, int throw_at, std::chrono::milliseconds delay)
      : frames_(frames), skip_(skip), throw_at_(throw_at), delay_(delay) {
    camera_.width = 4;
    camera_.height = 3;
  }
  FrameResult Next() override {
    std::this_thread::sleep_for(delay_);
    const int i = calls_++;
    if (i == throw_at_)
      throw std::runtime_error("device unplugged at " + std::to_string(i));
    FrameResult result;
    if (i >= frames_)
      return result;
    if (i == skip_) {
      result.status = FrameStatus::kSkipped;
      result.message = "frame " + std::to_string(i) + " unreadable";
      return result;
    }
    result.status = FrameStatus::kFrame;
    result.frame.index = i;
    result.frame.t_ns = 1000 * (i + 1);
    result.frame.bgr = cv::Mat(3, 4, CV_8UC3, cv::Scalar(i, i, i));
    return result;
  }
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return frames_; }
  std::vector<StampedPose> groundtruth() const override { return {{5, Pose3(), Matrix6d::Zero()}}; }
  std::string description() const override { return "scripted"; }
  std::atomic<int> calls_{0};

 private:
  int frames_, skip_, throw_at_;
  std::chrono::milliseconds delay_;
  PinholeCamera camera_;
};

TEST(ReadAheadSourceTest, GivesTheSourcesFramesSkipsAndEndInOrder) {
  auto inner = std::make_unique<ScriptedSource>(6, 2, -1, std::chrono::milliseconds(0));
  ScriptedSource* scripted = inner.get();
  ReadAheadSource source(std::move(inner), 2);
  EXPECT_EQ(source.size(), 6);
  EXPECT_EQ(source.description(), "scripted");
  ASSERT_EQ(source.groundtruth().size(), 1u);
  EXPECT_EQ(source.camera().width, 4);
  for (int i = 0; i < 6; ++i) {
    const FrameResult r = source.Next();
    if (i == 2) {
      EXPECT_EQ(r.status, FrameStatus::kSkipped);
      EXPECT_EQ(r.message, "frame 2 unreadable");
      continue;
    }
    ASSERT_EQ(r.status, FrameStatus::kFrame) << i;
    EXPECT_EQ(r.frame.index, i);
    EXPECT_EQ(r.frame.t_ns, 1000 * (i + 1));
    EXPECT_EQ(r.frame.bgr.at<cv::Vec3b>(0, 0)[0], i);
  }
  EXPECT_EQ(source.Next().status, FrameStatus::kEnd);
  EXPECT_EQ(source.Next().status, FrameStatus::kEnd);  // And again, without asking the source.
  EXPECT_EQ(scripted->calls_.load(), 7);
}

TEST(ReadAheadSourceTest, ReadsAheadOnlyAsFarAsAsked) {
  auto inner = std::make_unique<ScriptedSource>(100, -1, -1, std::chrono::milliseconds(1));
  ScriptedSource* scripted = inner.get();
  ReadAheadSource source(std::move(inner), 3);
  ASSERT_EQ(source.Next().frame.index, 0);
  // The reader fills its 3 places (waited for, up to 60 s on a busy machine) and stops there: a
  // reader that went on would have asked again within 30 ms.
  for (int wait = 0; wait < 30000 && !(scripted->calls_.load() >= 4); ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(scripted->calls_.load(), 4);
  EXPECT_TRUE(source.Ready());
  // Destroyed with frames waiting and the source not at its end: it stops without hanging.
}

TEST(ReadAheadSourceTest, AnErrorComesOutWhereTheSourceThrewIt) {
  ReadAheadSource source(std::make_unique<ScriptedSource>(10, -1, 3, std::chrono::milliseconds(0)),
                         2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(source.Next().frame.index, i);
  try {
    source.Next();
    FAIL() << "expected the source's error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "device unplugged at 3");
  }
  EXPECT_EQ(source.Next().status, FrameStatus::kEnd);  // Reading stopped at the error.
}

TEST(ReadAheadSourceTest, RefusesNoSourceAndNoPlaces) {
  EXPECT_THROW(ReadAheadSource(nullptr, 2), std::invalid_argument);
  EXPECT_THROW(
      ReadAheadSource(std::make_unique<ScriptedSource>(1, -1, -1, std::chrono::milliseconds(0)), 0),
      std::invalid_argument);
}

TEST(WorkerThreadTest, RunsEachTaskAwayFromTheCallerAndRethrowsItsError) {
  WorkerThread worker;
  worker.Wait();  // Nothing running: returns.
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id ran_on;
  int runs = 0;
  for (int i = 0; i < 50; ++i) {
    worker.Start([&] {
      ran_on = std::this_thread::get_id();
      ++runs;
    });
    worker.Wait();
  }
  EXPECT_EQ(runs, 50);
  EXPECT_NE(ran_on, caller);
  worker.Start([] { throw std::runtime_error("odometry failed"); });
  EXPECT_THROW(worker.Wait(), std::runtime_error);
  worker.Wait();  // The error came out once.
  std::atomic<bool> release{false};
  worker.Start([&] {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  EXPECT_THROW(worker.Start([] {}), std::logic_error);  // One task at a time.
  release = true;
  worker.Wait();
}

// The executables' malloc settings take effect on this (glibc) machine. The first version tested
// __GLIBC__ before any C library header had defined it, and silently changed nothing.
// glibc's malloc takes the setting; a sanitizer's allocator replaces glibc's, ignores mallopt, and
// the function must say so rather than claim an effect it did not have.
#if defined(__SANITIZE_ADDRESS__)
#define MBFUSE_ASAN_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MBFUSE_ASAN_ALLOCATOR 1
#endif
#endif
TEST(ProcessMemoryTest, KeepFreedImageMemoryTakesEffectOnGlibcMallocOnly) {
#if defined(__GLIBC__) && !defined(MBFUSE_ASAN_ALLOCATOR)
  EXPECT_TRUE(KeepFreedImageMemory());
#else
  EXPECT_FALSE(KeepFreedImageMemory());
#endif
}

}  // namespace
}  // namespace mbfuse
