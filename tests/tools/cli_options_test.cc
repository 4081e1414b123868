// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run's command line reaches every declared option: --set for each key, each to a value
// other than its default, and --print-config shows them all; the shortcuts win over the file.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/common/child_process.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/option_table.h"
#include "testing/option_values.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using namespace std::chrono_literals;

// The configuration mbfuse_run prints for these arguments, read back.
RunOptions PrintedConfig(const std::vector<std::string>& arguments, const testing::TempDir& dir) {
  std::vector<std::string> argv = {MBFUSE_RUN, "--print-config"};
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  const std::string printed = dir / "printed.yaml";
  ChildProcess run(argv, printed);
  EXPECT_EQ(run.Wait(60s), 0) << "see " << printed;
  RunOptions read;
  ReadPipelineConfig(printed, &read);
  return read;
}

TEST(CliOptionsTest, EveryOptionArrivesFromTheCommandLine) {
  testing::TempDir dir;
  const RunOptions defaults;
  std::vector<std::string> arguments;
  std::map<std::string, std::string> expected;
  for (const OptionDeclaration& d : OptionTable()) {
    expected[d.key] = testing::NonDefaultValue(d, defaults);
    arguments.insert(arguments.end(), {"--set", d.key + "=" + expected[d.key]});
  }
  const RunOptions read = PrintedConfig(arguments, dir);
  for (const OptionDeclaration& d : OptionTable()) EXPECT_EQ(d.get(read), expected[d.key]) << d.key;
}

TEST(CliOptionsTest, TheCommandLineWinsOverTheFileAndSingleThreadIsOneThread) {
  testing::TempDir dir;
  testing::WriteText(dir / "c.yaml",
                     "mode: \"ekf\"\nsmoother:\n  window_size: 30\nodometry:\n  ratio: 0.7\n");
  const RunOptions read = PrintedConfig(
      {"--config", dir / "c.yaml", "--mode", "reset", "--window-size", "12", "--single-thread"},
      dir);
  EXPECT_EQ(read.pipeline.mode, FusionMode::kReset);
  EXPECT_EQ(read.pipeline.smoother.window_size, 12);
  EXPECT_EQ(read.pipeline.odometry.ratio, 0.7);  // From the file: the command line did not set it.
  EXPECT_FALSE(read.pipeline.concurrent);
  EXPECT_EQ(read.read_ahead_frames, 0);
}

TEST(CliOptionsTest, AnOutOfRangeSettingIsOneErrorNamingTheKey) {
  testing::TempDir dir;
  const std::string log = dir / "err.txt";
  ChildProcess run({MBFUSE_RUN, "--print-config", "--set", "fuser.gate_quantile=2"}, log);
  EXPECT_EQ(run.Wait(60s), 1);
  std::ifstream file(log);
  const std::string said((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(said.find("fuser.gate_quantile"), std::string::npos) << said;
  EXPECT_NE(said.find("[0, 1]"), std::string::npos) << said;
}

}  // namespace
}  // namespace mbfuse
