// libFuzzer harness: ROS 1 bag files (drivers/replay/rosbag.hpp), the reader that
// replay and attention-eval open on recordings from other robots. The input is a whole
// file (in memory, through memfd); every message is read and, by its connection's type,
// deserialised. Also the raw input straight into each deserialiser. Only BagError and
// MessageError may come out, and no descriptor may stay open: anything else is a finding.
#include <cstdint>
#include <string>
#include <vector>

#include "tests/fuzz/memfd.hpp"
#include "drivers/replay/rosbag.hpp"

using namespace att::drivers::replay;

namespace {

template <typename M>
void try_decode(const std::uint8_t* d, std::size_t n) {
  M m;
  try {
    deserialize(d, n, m);
  } catch (const MessageError&) {
  }
}

void decode_as(const std::string& type, const std::vector<std::uint8_t>& b) {
  if (type == "sensor_msgs/LaserScan") try_decode<RosLaserScan>(b.data(), b.size());
  if (type == "nav_msgs/Odometry") try_decode<RosOdometry>(b.data(), b.size());
  if (type == "geometry_msgs/PoseArray") try_decode<RosPoseArray>(b.data(), b.size());
  if (type == "tf2_msgs/TFMessage" || type == "tf/tfMessage") try_decode<RosTfMessage>(b.data(), b.size());
}

void read_bag(const std::uint8_t* data, std::size_t size) {
  const att::fuzz::MemFile file(data, size, "fuzz.bag");
  if (!file.ok()) return;
  try {
    BagReader bag(file.path());
    (void)bag.topics();
    std::vector<std::uint8_t> bytes;
    std::size_t n = 0;
    for (const BagMessageRef& m : bag.messages()) {
      if (++n > 2000) break;
      try {
        bag.read(m, bytes);
      } catch (const BagError&) {
        continue;
      }
      decode_as(bag.connection(m).type, bytes);
    }
  } catch (const BagError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try_decode<RosLaserScan>(data, size);
  try_decode<RosOdometry>(data, size);
  try_decode<RosPoseArray>(data, size);
  try_decode<RosTfMessage>(data, size);

  const att::fuzz::FdLeakCheck fds;
  read_bag(data, size);
  if (fds.leaked()) std::abort();  // a rejected bag must not leave its descriptor open
  return 0;
}
