// libFuzzer harness: the CDR decoder of every ROS 2 message type (drivers/ros2msg), what
// the DDS layer and the MCAP replay feed with bytes from other programs. The input is
// decoded as each type; only att::cdr::Error may come out, and whatever decodes must
// re-encode and decode to the same bytes: anything else is a finding.
#include <cstdint>
#include <cstdlib>
#include <tuple>
#include <vector>

#include "drivers/ros2msg/messages.hpp"

using namespace att::ros2msg;

namespace {

template <class M>
void try_decode(const std::uint8_t* d, std::size_t n) {
  M m;
  try {
    decode(d, n, m);
  } catch (const att::cdr::Error&) {
    return;
  }
  std::vector<std::uint8_t> again, twice;
  encode(m, again);
  M back;
  decode(again.data(), again.size(), back);
  encode(back, twice);
  if (again != twice) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::apply([&](auto... t) { (try_decode<decltype(t)>(data, size), ...); },
             std::tuple<Time, Duration, Header, ColorRGBA, Point, Vector3, Quaternion, Pose, Transform,
                        TransformStamped, PointStamped, Twist, PoseWithCovariance, TwistWithCovariance, LaserScan,
                        PointField, PointCloud2, CompressedImage, Image, JointState, Odometry, TFMessage,
                        UVCoordinate, MeshFile, Marker, MarkerArray, Log>{});
  return 0;
}
