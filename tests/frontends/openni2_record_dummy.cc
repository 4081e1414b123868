// SPDX-License-Identifier: BSD-3-Clause
// openni2_record_dummy OUT.oni: records three frames of OpenNI2's Dummy device, for
// openni2_test, which runs this in its own process (see there why). Exits 0 once the file is
// written, without OpenNI::shutdown, which crashes in OpenNI2 2.2 after a Dummy recording.
#include <cstdio>
#include <cstdlib>

#include <OpenNI.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: openni2_record_dummy OUT.oni\n");
    return 2;
  }
  bool ok = openni::OpenNI::initialize() == openni::STATUS_OK;
  openni::Device device;
  ok = ok && device.open("Dummy") == openni::STATUS_OK;
  openni::VideoStream depth, color;
  ok = ok && depth.create(device, openni::SENSOR_DEPTH) == openni::STATUS_OK &&
       color.create(device, openni::SENSOR_COLOR) == openni::STATUS_OK;
  if (ok) {
    depth.start();
    color.start();
    openni::Recorder recorder;
    ok = recorder.create(argv[1]) == openni::STATUS_OK;
    recorder.attach(depth, false);
    recorder.attach(color, false);
    recorder.start();
    openni::VideoFrameRef frame;
    for (int i = 0; ok && i < 3; ++i) {
      ok = depth.readFrame(&frame) == openni::STATUS_OK &&
           color.readFrame(&frame) == openni::STATUS_OK;
    }
    recorder.stop();
    recorder.destroy();
    depth.stop();
    color.stop();
    depth.destroy();
    color.destroy();
    device.close();
  }
  if (!ok)
    std::fprintf(stderr, "openni2_record_dummy: %s\n", openni::OpenNI::getExtendedError());
  std::fflush(stderr);
  std::_Exit(ok ? 0 : 1);
}
