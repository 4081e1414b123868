// SPDX-License-Identifier: BSD-3-Clause
// Google Benchmark: smoothing update time against window size and against sequence length.
// Each iteration times a block of 700 consecutive updates (600 odometry + ~100 absolute poses at
// 30/5 Hz with dropouts and outliers); the reported time is per update.
#include <benchmark/benchmark.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/measurement_streams/measurement_streams.h"

namespace {

constexpr int kBlock = 700;

const mbfuse::SimulatedStreams& LongSequence() {
  static const mbfuse::SimulatedStreams sequence =
      mbfuse::SimulateStreams(mbfuse::StreamScenario::kLongLoop, mbfuse::StreamOptions(), 1);
  return sequence;
}

void Apply(mbfuse::Fuser& fuser, const mbfuse::StreamEvent& event) {
  if (event.kind == mbfuse::StreamEvent::Kind::kOdometry) {
    fuser.AddOdometry(event.odometry);
  } else {
    benchmark::DoNotOptimize(fuser.AddAbsolute(event.absolute));
  }
}

// Per-update time once the window is full, for window sizes 10, 30, 100.
void BM_SmoothingUpdateVsWindowSize(benchmark::State& state) {
  const auto& events = LongSequence().events;
  mbfuse::SmootherOptions options;
  options.window_size = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    auto fuser = mbfuse::MakeFuser(mbfuse::FusionMode::kSmoothing, mbfuse::FuserOptions(), options);
    for (int i = 0; i < 1000; ++i) {
      Apply(*fuser, events[i]);
    }
    state.ResumeTiming();
    for (int i = 1000; i < 1000 + kBlock; ++i) {
      Apply(*fuser, events[i]);
    }
  }
  state.SetItemsProcessed(state.iterations() * kBlock);
}
BENCHMARK(BM_SmoothingUpdateVsWindowSize)
    ->Arg(10)
    ->Arg(30)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond);

// Per-update time after n updates (30-pose window): fixed-lag cost must not grow with time.
void BM_SmoothingUpdateAfterNUpdates(benchmark::State& state) {
  const auto& events = LongSequence().events;
  const auto start = static_cast<std::size_t>(state.range(0));
  mbfuse::FuserOptions options;
  options.keep_trajectory = false;
  mbfuse::SmootherOptions window;
  window.window_size = 30;
  for (auto _ : state) {
    state.PauseTiming();
    auto fuser = mbfuse::MakeFuser(mbfuse::FusionMode::kSmoothing, options, window);
    for (std::size_t i = 0; i < start; ++i) {
      Apply(*fuser, events[i]);
    }
    state.ResumeTiming();
    for (std::size_t i = start; i < start + kBlock; ++i) {
      Apply(*fuser, events[i]);
    }
  }
  state.SetItemsProcessed(state.iterations() * kBlock);
}
BENCHMARK(BM_SmoothingUpdateAfterNUpdates)
    ->Arg(100)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
