#pragma once
// A ROS 2-compatible DDS layer on Eclipse Cyclone DDS's C API (Debian's cyclonedds-dev;
// docs/ros2.md). What it does that a ROS 2 node's rmw layer does:
//   * one participant per process, USER_DATA "enclave=/;" (ROS 2 tools ignore a
//     participant without it);
//   * endpoints on DDS topics "rt/<ros topic>" with the types of ros2_types.idl (generated
//     from the real .msg files, compiled by idlc at build time: pkg::msg::dds_::Type_,
//     @final, no @key), plain CDR (XCDR1), USER_DATA "typehash=RIHS01_<hex>;" (REP 2011);
//   * QoS as ROS 2's profiles (Qos below);
//   * the node graph: ParticipantEntitiesInfo on "ros_discovery_info" (Graph below), so
//     `ros2 node list` shows the node.
// Nothing here runs on a real-time thread: the ros2 sink calls it from its own thread.
// Errors (a bad configuration file, an entity Cyclone refuses) throw dds::Error.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

namespace att::dds {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// ROS 2's QoS profiles (rmw_qos_profile_*, tf2_ros).
enum class Qos {
  kSensor,     ///< sensor data: BEST_EFFORT, KEEP_LAST 5, VOLATILE
  kDefault,    ///< RELIABLE, KEEP_LAST 10, VOLATILE
  kTf,         ///< /tf: RELIABLE, KEEP_LAST 100, VOLATILE
  kLatched,    ///< /tf_static, ros_discovery_info: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1
};
const char* to_string(Qos q);

/// The REP 2011 hash ("RIHS01_<64 hex>") of a ROS type ("people_msgs/msg/People"), from
/// the Jazzy definitions (type_hashes.inc); "" for a type we do not know.
std::string_view type_hash(std::string_view ros_type);

/// ROS distribution: decides the Gid size of ros_discovery_info (24 bytes on Humble,
/// 16 on Iron and later).
enum class Distro { kHumble, kIron, kJazzy };
Distro parse_distro(const std::string& name);  // throws Error

using Gid = std::array<std::uint8_t, 16>;

struct ParticipantOptions {
  int domain = 0;
  /// Cyclone configuration: a file path (read as file://), or "" for Cyclone's own
  /// default (the CYCLONEDDS_URI environment variable, else multicast on every interface).
  std::string config_file;
  std::string enclave = "/";
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& o);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return pp_; }
  Gid gid() const { return gid_of(pp_); }
  static Gid gid_of(dds_entity_t e);

  /// A writer / reader on DDS topic `dds_topic` (e.g. "rt/people") of ROS type
  /// `ros_type` (for the type hash). The topic is created once per name.
  dds_entity_t writer(const std::string& dds_topic, const dds_topic_descriptor_t* desc, std::string_view ros_type,
                      Qos q);
  dds_entity_t reader(const std::string& dds_topic, const dds_topic_descriptor_t* desc, std::string_view ros_type,
                      Qos q);
  /// Every writer and reader made so far (for the node graph).
  const std::vector<dds_entity_t>& writers() const { return writers_; }
  const std::vector<dds_entity_t>& readers() const { return readers_; }

 private:
  dds_entity_t topic(const std::string& name, const dds_topic_descriptor_t* desc);
  dds_entity_t pp_ = 0;
  std::map<std::string, dds_entity_t> topics_;
  std::vector<dds_entity_t> writers_, readers_;
};

/// The one participant of this process on a domain (ROS 2's rmw makes one per context):
/// the ros2 sink and the ros2 HAL backends (drivers/ros2in) share it, so the node graph
/// (ros_discovery_info) lists their readers too. The first call creates it; later calls
/// with the same domain and configuration file get the same one; different options while
/// it lives throw Error (one process, one DDS configuration). Entities are made on one
/// thread (start-up), before the threads that use them run.
std::shared_ptr<Participant> shared_participant(const ParticipantOptions& o);

/// The QoS of a profile, with USER_DATA typehash=<hash>; (caller deletes).
dds_qos_t* make_qos(Qos q, std::string_view ros_type);

/// Readers matched by a writer (publication matched, current count); -1 on error.
int matched_readers(dds_entity_t writer);
/// Writers matched by a reader; -1 on error.
int matched_writers(dds_entity_t reader);
/// A reader's SAMPLE_LOST and SAMPLE_REJECTED totals (Cyclone's own counts); -1 on error.
long samples_lost(dds_entity_t reader);
long samples_rejected(dds_entity_t reader);

/// Samples of DDS topic `dds_topic` ("rt/scan") that Cyclone dropped because they did not
/// deserialise (short, a wrong encapsulation, a length past the end) since the process
/// started, and the reason Cyclone gave for the last one. Cyclone has no status for them,
/// only a warning in its log ("deserialization <topic>/<type> failed (<why>)"): a log sink
/// installed with the first shared_participant() counts those per topic (and writes every
/// log line to stderr as Cyclone's default sink does).
std::uint64_t deserialization_failures(const std::string& dds_topic, std::string* last_reason = nullptr);

/// The topic descriptor of ParticipantEntitiesInfo for a distribution (Humble: the
/// 24-byte Gid layout under the real type name).
const dds_topic_descriptor_t* discovery_descriptor(Distro d);

/// The node graph entry of one node in this participant: ParticipantEntitiesInfo on
/// "ros_discovery_info" (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1), with the Gid layout of
/// the distribution. publish() after the endpoints are made.
class Graph {
 public:
  Graph(Participant& p, Distro d, std::string node_namespace, std::string node_name);
  void publish();
  dds_entity_t writer() const { return wr_; }

 private:
  Participant& p_;
  Distro distro_;
  std::string ns_, name_;
  dds_entity_t wr_ = 0;
};

}  // namespace att::dds
