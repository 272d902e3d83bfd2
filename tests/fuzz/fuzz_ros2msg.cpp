// libFuzzer harness: the CDR decoder of every ROS 2 message type (drivers/ros2msg), what
// the DDS layer and the MCAP replay feed with bytes from other programs. Input: one byte
// choosing the type (byte % 28: 0..26 one of the types below, 27 all of them in turn),
// then the CDR bytes. Only att::cdr::Error may come out, and whatever decodes must
// re-encode and decode to the same bytes: anything else is a finding.
// One type per input: a decoder's error is an exception, and under ASan every throw
// costs a system call (sigaltstack), so decoding each input as all 27 types (most of
// them throwing) ran at about 1,400 inputs/s; one type per input lets the fuzzer tell
// which decoder a mutation helped.
#include <cstdint>
#include <cstdlib>
#include <tuple>
#include <utility>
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

using Types = std::tuple<Time, Duration, Header, ColorRGBA, Point, Vector3, Quaternion, Pose, Transform,
                         TransformStamped, PointStamped, Twist, PoseWithCovariance, TwistWithCovariance, LaserScan,
                         PointField, PointCloud2, CompressedImage, Image, JointState, Odometry, TFMessage,
                         UVCoordinate, MeshFile, Marker, MarkerArray, Log>;
constexpr std::size_t kTypes = std::tuple_size_v<Types>;
static_assert(kTypes == 27, "the selector byte's meaning (and the seeds' first bytes) assume 27 types");

template <std::size_t... I>
void decode_one(std::size_t which, const std::uint8_t* d, std::size_t n, std::index_sequence<I...>) {
  ((which == I || which == kTypes ? try_decode<std::tuple_element_t<I, Types>>(d, n) : void()), ...);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  decode_one(data[0] % (kTypes + 1), data + 1, size - 1, std::make_index_sequence<kTypes>{});
  return 0;
}
