#pragma once
// An independent ROS 2 peer on eProsima Fast DDS (Debian's libfastrtps-dev), as a ROS 2
// node on rmw_fastrtps would be: its own participant on config/dds/fastdds-loopback.xml,
// readers and writers with ROS 2's QoS on "rt/..." topics. Types are carried as raw CDR
// (encapsulation header included) under the ROS 2 DDS type name; the tests decode them
// with eProsima Fast CDR (tests/dds/fastcdr_decode.hpp), not with attentiond's codec.
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace att::testing {

enum class PeerQos { kSensor, kDefault, kTf, kLatched };

struct RawSample {
  std::vector<std::uint8_t> bytes;                    ///< encapsulation header + CDR
  std::chrono::system_clock::time_point received;     ///< when the reader's listener got it
};

class FastDdsPeer {
 public:
  /// Throws std::runtime_error if Fast DDS cannot start (profile file, domain).
  FastDdsPeer(int domain, const std::string& profiles_xml);
  ~FastDdsPeer();
  /// A reader on `topic` (DDS name, e.g. "rt/people") of DDS type `type`; samples are
  /// kept in arrival order. Returns the reader's index for samples()/matched().
  int subscribe(const std::string& topic, const std::string& type, PeerQos q);
  std::vector<RawSample> samples(int reader) const;
  int matched_writers(int reader) const;
  /// A writer on `topic`; write() sends raw bytes as they are (they may be malformed).
  int advertise(const std::string& topic, const std::string& type, PeerQos q);
  bool write(int writer, const std::vector<std::uint8_t>& bytes);
  int matched_readers(int writer) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace att::testing
