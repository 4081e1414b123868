// SPDX-License-Identifier: BSD-3-Clause
// OpenNI2 without hardware: its "Dummy" driver exercises the streaming path.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <OpenNI.h>
#include <gtest/gtest.h>

#include "mbfuse/io/openni2_source.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

TEST(OpenNI2SourceTest, DummyDeviceStreamsFrames) {
  OpenNI2Source source({"Dummy", 2000});
  EXPECT_EQ(source.camera().width, 320);
  EXPECT_EQ(source.camera().height, 240);
  EXPECT_EQ(source.size(), -1);  // Live.
  int64_t last = -1;
  for (int i = 0; i < 3; ++i) {
    const FrameResult result = source.Next();
    ASSERT_EQ(result.status, FrameStatus::kFrame) << result.message;
    EXPECT_EQ(result.frame.bgr.type(), CV_8UC3);
    EXPECT_EQ(result.frame.depth_m.type(), CV_32FC1);
    EXPECT_EQ(result.frame.depth_m.size(), result.frame.bgr.size());
    EXPECT_GT(result.frame.t_ns, last);
    last = result.frame.t_ns;
  }
}

TEST(OpenNI2SourceTest, NoDeviceOrNoFileIsOneClearError) {
  // This machine has no sensor attached; a user's may, in which case this opens it instead.
  try {
    OpenNI2Source any({"", 500});
    SUCCEED() << "a device is connected: " << any.description();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no device connected"), std::string::npos) << e.what();
  }
  MBFUSE_EXPECT_THROW_WITH(
      OpenNI2Source({"/nonexistent/recording.oni", 500}), std::runtime_error, "recording.oni");
}

// Records three frames of OpenNI2's Dummy device to `path` with openni2_record_dummy, in its own
// process. OpenNI2 2.2's Dummy driver thread now and then crashes or hangs while a recording is
// made and closed (in ctest -j2 beside heavy suites, and once in CI with this suite alone): in
// another process neither takes the test with it. (A fork would not do: the child would inherit
// this process's initialised OpenNI without its driver threads, and block.) A recording that has
// not finished in 20 s is killed and made again, at most three times.
bool RecordDummyDevice(const std::string& path) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::filesystem::remove(path);
    const std::string command =
        "timeout -s KILL 20 '" MBFUSE_OPENNI2_RECORD_DUMMY "' '" + path + "'";
    if (std::system(command.c_str()) == 0 && std::filesystem::exists(path))
      return true;
  }
  return false;
}

TEST(OpenNI2SourceTest, UnplayableRecordingIsRefusedInsteadOfBlocking) {
  // OpenNI2 records its Dummy device without the cropping property, and its player then delivers
  // no frame and blocks in readFrame (measured). Opening such a file must fail at once.
  testing::TempDir dir;
  const std::string path = dir / "dummy.oni";
  ASSERT_TRUE(RecordDummyDevice(path)) << "OpenNI2 could not record its Dummy device";
  MBFUSE_EXPECT_THROW_WITH(OpenNI2Source({path, 500}), std::runtime_error, "dummy.oni", "cropping");
}

}  // namespace
}  // namespace mbfuse

// OpenNI2 2.2's Dummy driver never joins its stream threads, so libOpenNI2's static destructors at
// exit() run while they read the device: under AddressSanitizer that is a SEGV after every test
// has passed (and the process may still exit 0). The process ends here instead, with gtest's result
// and without those destructors (nor LeakSanitizer's check at exit, for this binary alone).
int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  std::fflush(nullptr);
  std::_Exit(result);
}
