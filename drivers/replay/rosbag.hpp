#pragma once
// Reader for ROS 1 bag files, format 2.0 (no ROS needed), and deserialisers for the
// message types attentiond replays.
//
// Wire format ("ROS Bag Format 2.0", public spec; all integers little-endian):
//   file    := "#ROSBAG V2.0\n" record*
//   record  := u32 header_len, header, u32 data_len, data
//   header  := field*, field := u32 field_len, name '=' value   (field_len covers both)
//   op (1 byte field "op"):
//     0x03 bag header   index_pos u64, conn_count u32, chunk_count u32 (data = padding)
//     0x05 chunk        compression ("none" | "bz2" | "lz4"), size u32 (uncompressed);
//                       data = records (0x07 connection, 0x02 message data)
//     0x07 connection   conn u32, topic; data = header-style fields topic, type, md5sum,
//                       message_definition [, callerid, latching]
//     0x02 message data conn u32, time u64 (u32 sec, u32 nsec); data = serialised message
//     0x04 index data   ver u32 = 1, conn u32, count u32; data = count x (u64 time, u32 offset)
//     0x06 chunk info   ver, chunk_pos u64, start_time, end_time, count; data = per-conn counts
// This reader does not trust the index: it walks every record once at open time, keeps
// a compact table of messages (chunk, offset, time, connection), and reads a message's
// bytes on demand (the last decompressed chunk is cached). So a bag whose index was never
// written (recording killed) still opens, and a truncated or corrupt bag gives a
// BagError naming the file and byte offset, never a crash. Compression: "none" always;
// "bz2" and "lz4" when the build found libbz2 / liblz4 (see kBagSupports*), otherwise a
// BagError saying so.
//
// Message serialisation (ROS 1): little-endian, string = u32 length + bytes, variable
// array = u32 count + elements, fixed array = elements, time = u32 sec + u32 nsec.
//
// Not thread-safe: one BagReader per thread.
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/types.hpp"

namespace att::drivers::replay {

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

extern const bool kBagSupportsBz2;
extern const bool kBagSupportsLz4;

/// ROS time (seconds and nanoseconds since the Unix epoch, or since any origin).
struct RosTime {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::uint64_t ns() const { return static_cast<std::uint64_t>(sec) * 1000000000ull + nsec; }
  double seconds() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec); }
  bool operator==(const RosTime&) const = default;
  bool is_zero() const { return sec == 0 && nsec == 0; }
};

struct BagConnection {
  std::uint32_t id = 0;
  std::string topic;
  std::string type;  ///< e.g. "sensor_msgs/LaserScan"
  std::string md5sum;
  std::string message_definition;
  std::string callerid;
};

/// One message of the bag (location only; bytes via BagReader::read).
struct BagMessageRef {
  std::uint32_t connection = 0;  ///< index into BagReader::connections()
  RosTime time;                  ///< record (receive) time
  std::uint32_t chunk = 0;       ///< index of the chunk (or kNoChunk for a top-level record)
  std::uint64_t offset = 0;      ///< data offset: within the chunk, or in the file
  std::uint32_t size = 0;        ///< data bytes
  static constexpr std::uint32_t kNoChunk = 0xffffffffu;
};

class BagReader {
 public:
  /// Opens and indexes the bag. Throws BagError ("file: offset N: what") on any problem.
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<BagConnection>& connections() const { return connections_; }
  /// Distinct topics, sorted.
  std::vector<std::string> topics() const;
  /// Message type of a topic, or "" if absent.
  std::string topic_type(const std::string& topic) const;
  /// All messages in the bag, in file order.
  const std::vector<BagMessageRef>& messages() const { return messages_; }
  /// Messages on the given topics (all if empty), sorted by record time (stable).
  std::vector<BagMessageRef> messages(const std::vector<std::string>& topics) const;
  std::size_t message_count(const std::string& topic) const;
  /// Earliest and latest record time (zero if the bag has no messages).
  RosTime start_time() const { return start_; }
  RosTime end_time() const { return end_; }

  /// The serialised bytes of a message. Throws BagError on I/O or decompression errors.
  void read(const BagMessageRef& m, std::vector<std::uint8_t>& out);
  const BagConnection& connection(const BagMessageRef& m) const { return connections_[m.connection]; }

 private:
  struct Chunk {
    std::uint64_t data_offset = 0;  ///< file offset of the (compressed) chunk data
    std::uint32_t data_size = 0;
    std::uint32_t uncompressed_size = 0;
    std::string compression;
  };
  void index();
  void index_records(const std::uint8_t* data, std::size_t size, std::uint64_t base, std::uint32_t chunk, bool in_chunk);
  void load_chunk(std::uint32_t i);
  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const;

  std::string path_;
  std::ifstream file_;
  std::uint64_t file_size_ = 0;
  std::vector<BagConnection> connections_;
  std::vector<std::uint32_t> conn_ids_;  ///< bag connection id of connections_[i]
  std::vector<Chunk> chunks_;
  std::vector<BagMessageRef> messages_;
  RosTime start_, end_;
  std::uint32_t cached_chunk_ = BagMessageRef::kNoChunk;
  std::vector<std::uint8_t> chunk_buf_;
};

// ---------------------------------------------------------------- messages ----

/// Thrown by the deserialisers when a message is shorter than its type requires or a
/// length field is implausible.
class MessageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RosHeader {
  std::uint32_t seq = 0;
  RosTime stamp;
  std::string frame_id;
};

struct RosLaserScan {  ///< sensor_msgs/LaserScan
  RosHeader header;
  float angle_min = 0, angle_max = 0, angle_increment = 0, time_increment = 0, scan_time = 0, range_min = 0,
        range_max = 0;
  std::vector<float> ranges, intensities;
};

struct RosPose {  ///< geometry_msgs/Pose
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct RosOdometry {  ///< nav_msgs/Odometry
  RosHeader header;
  std::string child_frame_id;
  RosPose pose;
  std::array<double, 36> pose_covariance{};
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< twist, in child_frame_id
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  std::array<double, 36> twist_covariance{};
};

struct RosPoseArray {  ///< geometry_msgs/PoseArray
  RosHeader header;
  std::vector<RosPose> poses;
};

struct RosTransformStamped {  ///< geometry_msgs/TransformStamped
  RosHeader header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct RosTfMessage {  ///< tf/tfMessage and tf2_msgs/TFMessage (same layout)
  std::vector<RosTransformStamped> transforms;
};

void deserialize(const std::uint8_t* data, std::size_t size, RosLaserScan& out);
void deserialize(const std::uint8_t* data, std::size_t size, RosOdometry& out);
void deserialize(const std::uint8_t* data, std::size_t size, RosPoseArray& out);
void deserialize(const std::uint8_t* data, std::size_t size, RosTfMessage& out);

/// Serialisers (the inverse), used by tests and tools that write fixtures.
void serialize(const RosLaserScan& m, std::vector<std::uint8_t>& out);
void serialize(const RosOdometry& m, std::vector<std::uint8_t>& out);
void serialize(const RosPoseArray& m, std::vector<std::uint8_t>& out);
void serialize(const RosTfMessage& m, std::vector<std::uint8_t>& out);

/// Minimal bag writer (fixtures, tools): one chunk per `chunk_bytes` of messages, with
/// index data, connection and chunk info records after the chunks, so ROS tools can
/// read the result too. compression: "none", or "bz2"/"lz4" if supported.
/// Throws BagError on I/O failure. close() (or the destructor) finishes the file.
class BagWriter {
 public:
  explicit BagWriter(const std::string& path, std::string compression = "none", std::size_t chunk_bytes = 1 << 20);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  /// Returns the connection id. md5sum/definition may be empty for fixtures.
  std::uint32_t add_connection(const std::string& topic, const std::string& type, const std::string& md5sum = {},
                               const std::string& definition = {});
  void write(std::uint32_t conn, RosTime t, const std::vector<std::uint8_t>& data);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// md5sums of the supported types (what rosbag writes in connection records).
inline constexpr const char* kLaserScanMd5 = "90c7ef2dc6895d81024acba2ac42f369";
inline constexpr const char* kOdometryMd5 = "cd5e73d190d741a2f92e81eda573aca7";
inline constexpr const char* kPoseArrayMd5 = "916c28c5764443f268b296bb671b9d97";
inline constexpr const char* kTfMessageMd5 = "94810edda583a504dfda3829e70d7eec";

/// hal conversions. stamp is set by the caller (see replay_driver.hpp for the time map);
/// seq and frame_id are copied.
void to_hal(const RosLaserScan& m, hal::LaserScan& out);
void to_hal(const RosOdometry& m, hal::Odometry& out);

/// Bag time to hal::Time: the same number of nanoseconds since the hal clock's epoch
/// (so a bag's stamps keep their differences and their order across topics).
inline hal::Time to_hal_time(const RosTime& t) {
  return hal::Time(std::chrono::duration_cast<hal::Duration>(std::chrono::nanoseconds(t.ns())));
}

/// Type names accepted by each deserialiser.
bool is_laser_scan_type(const std::string& type);
bool is_odometry_type(const std::string& type);
bool is_pose_array_type(const std::string& type);
bool is_tf_type(const std::string& type);

}  // namespace att::drivers::replay
