#pragma once
// The "ros2" sink: attentiond as a ROS 2 node over DDS (docs/ros2.md). On its own
// SCHED_OTHER thread it turns the output stream into ROS 2 messages and writes them with
// the DDS layer (drivers/dds): /tf and the RViz markers (from daemon/sinks/scene.*), /people, /humans/bodies/tracked, the gesture topics,
// /diagnostics (from `status`, asked through the request channel), optionally the scans,
// the ToF cloud and the joint states. It is woken by every tracks update (wake_on), so
// /people leaves as soon as the tracker publishes. No DDS call happens on any other thread.
#include <memory>

#include "daemon/sinks/ros2_params.hpp"
#include "daemon/sinks/sink.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

/// The sink, or a clear error (std::runtime_error) when DDS cannot start (bad XML file,
/// domain id). fake: use the shipped loopback-only profile unless dds_config names one.
std::unique_ptr<Sink> make_ros2_sink(const Ros2Params& p, const hal::RobotGeometry& geometry, bool fake);

}  // namespace att::daemon
