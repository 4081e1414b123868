// SPDX-License-Identifier: BSD-3-Clause
// OpenNI2 without hardware: its "Dummy" driver exercises the streaming path.
#include "mbfuse/io/openni2_source.h"

#include <gtest/gtest.h>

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
  MBFUSE_EXPECT_THROW_WITH(OpenNI2Source({"/nonexistent/recording.oni", 500}), std::runtime_error,
                           "recording.oni");
}

}  // namespace
}  // namespace mbfuse
