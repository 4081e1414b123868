// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_node: the fuser behind ROS topics, TF and parameters (docs/ros.md; every parameter is in
// ros/launch/mbfuse.launch).
#include <exception>

#include <ros/ros.h>

#include "fuser_node.h"
#include "mbfuse/common/atomic_file.h"
#include "mbfuse/common/process_memory.h"
#include "mbfuse/runner/option_table.h"
#include "node_parameters.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "mbfuse_node");
  mbfuse::KeepFreedImageMemory();  // Fresh pages for every image cost more than converting it.
  try {
    ros::NodeHandle nh;
    ros::NodeHandle private_nh("~");
    const mbfuse::ros_bridge::NodeParameters parameters =
        mbfuse::ros_bridge::ReadNodeParameters(private_nh);
    if (!parameters.config_out.empty())
      mbfuse::WriteFileAtomically(parameters.config_out, mbfuse::ConfigAsYaml(parameters.run));
    mbfuse::ros_bridge::FuserNode node(nh, parameters);
    // One callback thread, so measurements reach the fuser in the order they arrived; the
    // images' pipeline runs on the node's own worker thread.
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("mbfuse_node: %s", e.what());
    return 1;
  }
  return 0;
}
