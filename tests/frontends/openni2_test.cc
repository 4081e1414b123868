// SPDX-License-Identifier: BSD-3-Clause
// OpenNI2 without hardware: its "Dummy" driver exercises the streaming path.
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

TEST(OpenNI2SourceTest, UnplayableRecordingIsRefusedInsteadOfBlocking) {
  // OpenNI2 records its Dummy device without the cropping property, and its player then delivers
  // no frame and blocks in readFrame (measured). Opening such a file must fail at once.
  testing::TempDir dir;
  const std::string path = dir / "dummy.oni";
  ASSERT_EQ(openni::OpenNI::initialize(), openni::STATUS_OK);
  {
    openni::Device device;
    ASSERT_EQ(device.open("Dummy"), openni::STATUS_OK);
    openni::VideoStream depth, color;
    ASSERT_EQ(depth.create(device, openni::SENSOR_DEPTH), openni::STATUS_OK);
    ASSERT_EQ(color.create(device, openni::SENSOR_COLOR), openni::STATUS_OK);
    depth.start();
    color.start();
    openni::Recorder recorder;
    ASSERT_EQ(recorder.create(path.c_str()), openni::STATUS_OK);
    recorder.attach(depth, false);
    recorder.attach(color, false);
    recorder.start();
    openni::VideoFrameRef frame;
    for (int i = 0; i < 3; ++i) {
      depth.readFrame(&frame);
      color.readFrame(&frame);
    }
    recorder.stop();
    recorder.destroy();
    depth.stop();
    color.stop();
    depth.destroy();
    color.destroy();
    device.close();
  }
  MBFUSE_EXPECT_THROW_WITH(OpenNI2Source({path, 500}), std::runtime_error, "dummy.oni", "cropping");
}

}  // namespace
}  // namespace mbfuse
